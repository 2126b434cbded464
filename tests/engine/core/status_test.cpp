#include "engine/core/status.h"

#include <gtest/gtest.h>

namespace saccade {
namespace {

Result<int> Parse(int v) {
  if (v < 0) return Status::BadInput("negative: " + std::to_string(v));
  return v * 2;
}

Status Chain(int v) {
  auto r = Parse(v);
  SACCADE_RETURN_IF_ERROR(r.status().ok() ? Status::Ok() : r.status());
  return Status::Ok();
}

TEST(StatusTest, CodesMapToTheCliExitConvention) {
  EXPECT_EQ(ExitCodeFor(StatusCode::kOk), 0);
  EXPECT_EQ(ExitCodeFor(StatusCode::kFailure), 1);
  EXPECT_EQ(ExitCodeFor(StatusCode::kInvalidArgument), 2);
  EXPECT_EQ(ExitCodeFor(StatusCode::kBadInput), 3);
  EXPECT_EQ(ExitCodeFor(StatusCode::kNotFound), 3);
  EXPECT_EQ(ExitCodeFor(StatusCode::kUnsupported), 3);
  EXPECT_EQ(ExitCodeFor(StatusCode::kCancelled), 1);
}

TEST(StatusTest, ResultHoldsValueOrError) {
  auto ok = Parse(21);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(*ok, 42);
  auto bad = Parse(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kBadInput);
  EXPECT_EQ(bad.status().ToString(), "bad input: negative: -1");
  EXPECT_THROW(bad.value(), CheckError);
  EXPECT_FALSE(Chain(-3).ok());
  EXPECT_TRUE(Chain(3).ok());
}

TEST(StatusTest, WithContextPrefixesTheMessage) {
  const Status st = Status::BadInput("byte 12: bad magic").WithContext("rec.raw");
  EXPECT_EQ(st.message(), "rec.raw: byte 12: bad magic");
  EXPECT_TRUE(Status::Ok().WithContext("x").ok());
  // A reader that named its file, named again by the caller: once.
  EXPECT_EQ(st.WithContext("rec.raw").message(), "rec.raw: byte 12: bad magic");
  EXPECT_EQ(st.WithContext("rec").message(), "rec: rec.raw: byte 12: bad magic");
}

TEST(StatusTest, CheckThrowsWithFileLineAndValues) {
  try {
    const int n = 3;
    SACCADE_CHECK_MSG(n > 5, "n=" << n);
    FAIL() << "no throw";
  } catch (const CheckError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("status_test.cpp"), std::string::npos) << what;
    EXPECT_NE(what.find("n > 5"), std::string::npos) << what;
    EXPECT_NE(what.find("n=3"), std::string::npos) << what;
  }
  EXPECT_THROW(Result<int>{Status::Ok()}, CheckError);
}

}  // namespace
}  // namespace saccade
