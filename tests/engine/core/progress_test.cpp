#include "engine/core/progress.h"

#include <gtest/gtest.h>

#include <vector>

namespace saccade {
namespace {

TEST(ProgressTest, SubRangesMapIntoTheParentRange) {
  std::vector<double> seen;
  Progress p([&](double f, const std::string&) {
    seen.push_back(f);
    return true;
  });
  const Progress second_half = p.sub(0.5, 1.0);
  EXPECT_TRUE(second_half.report(0.0));
  EXPECT_TRUE(second_half.report(0.5));
  EXPECT_TRUE(second_half.report(1.0));
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_DOUBLE_EQ(seen[0], 0.5);
  EXPECT_DOUBLE_EQ(seen[1], 0.75);
  EXPECT_DOUBLE_EQ(seen[2], 1.0);
}

TEST(ProgressTest, CallbackReturningFalseCancels) {
  int calls = 0;
  Progress p([&](double f, const std::string&) {
    ++calls;
    return f < 0.3;
  });
  EXPECT_TRUE(p.report(0.1));
  EXPECT_FALSE(p.report(0.4));
  EXPECT_TRUE(p.cancelled());
  EXPECT_FALSE(p.sub(0, 1).report(0.9));  // sub-reporters share the cancel state
  EXPECT_EQ(calls, 2);
}

TEST(ProgressTest, ThrottlesTinySteps) {
  int calls = 0;
  Progress p([&](double, const std::string&) {
    ++calls;
    return true;
  });
  for (int i = 0; i <= 100000; ++i) p.report(i / 100000.0);
  EXPECT_LE(calls, 1002);
  EXPECT_GE(calls, 1000);
}

TEST(ProgressTest, DefaultNeverCancels) {
  Progress p;
  EXPECT_TRUE(p.report(0.5));
  EXPECT_FALSE(p.cancelled());
  p.cancel();  // no state: nothing to cancel
  EXPECT_TRUE(p.report(0.6));
}

}  // namespace
}  // namespace saccade
