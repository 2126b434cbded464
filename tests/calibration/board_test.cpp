#include "calibration/board.h"

#include <gtest/gtest.h>

namespace saccade::calib {
namespace {

TEST(CheckerboardTest, ParsesColsByRows) {
  auto b = CheckerboardOptions::Parse("9x6", 0.025);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->inner_cols, 9);
  EXPECT_EQ(b->inner_rows, 6);
  const auto p = b->corner_positions();
  ASSERT_EQ(p.size(), 54u);
  EXPECT_DOUBLE_EQ(p[1].x(), 0.025);  // row-major: second corner is along the row
  EXPECT_DOUBLE_EQ(p[9].y(), 0.025);
  EXPECT_DOUBLE_EQ(p[53].x(), 8 * 0.025);
  EXPECT_DOUBLE_EQ(p[53].y(), 5 * 0.025);
}

TEST(CheckerboardTest, RejectsMalformedAndAmbiguousBoards) {
  EXPECT_FALSE(CheckerboardOptions::Parse("9by6", 1).ok());
  EXPECT_FALSE(CheckerboardOptions::Parse("9x6x2", 1).ok());
  EXPECT_FALSE(CheckerboardOptions::Parse("1x6", 1).ok());
  EXPECT_FALSE(CheckerboardOptions::Parse("9x6", 0).ok());
  auto square = CheckerboardOptions::Parse("7x7", 1);
  ASSERT_FALSE(square.ok());
  EXPECT_NE(square.status().message().find("ambiguous"), std::string::npos);
}

TEST(CheckerboardTest, JsonRoundTrip) {
  CheckerboardOptions b;
  b.inner_cols = 11;
  b.inner_rows = 8;
  b.square_m = 0.03;
  auto back = OptionsFromJson<CheckerboardOptions>(OptionsToJson(b));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->inner_cols, 11);
  EXPECT_EQ(back->inner_rows, 8);
  EXPECT_DOUBLE_EQ(back->square_m, 0.03);
}

}  // namespace
}  // namespace saccade::calib
