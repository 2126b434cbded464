// The board's share of an exposure, the model the clock offset is fitted with,
// on hand-computed cases.
#include <gtest/gtest.h>

#include "calibration/time_offset.h"

namespace saccade::calib {
namespace {

TEST(TimeOffset, BoardShareOfAnExposureWithInstantSwitches) {
  // Board shown from phase 0 to 5 ms of a 10 ms period; 2 ms exposures.
  EXPECT_DOUBLE_EQ(BoardShare(2500, 0, 5000, 10000, 2000), 1.0);
  EXPECT_DOUBLE_EQ(BoardShare(7500, 0, 5000, 10000, 2000), 0.0);
  EXPECT_DOUBLE_EQ(BoardShare(5000, 0, 5000, 10000, 2000), 0.5);
  EXPECT_DOUBLE_EQ(BoardShare(9500, 0, 5000, 10000, 2000), 0.25);  // [8.5, 10.5] ms: 0.5 ms of the next period
  EXPECT_DOUBLE_EQ(BoardShare(500, 0, 5000, 10000, 2000), 0.75);   // wraps back into the previous period
  // Shown across the period's end: from 8 ms to 3 ms.
  EXPECT_DOUBLE_EQ(BoardShare(0, 8000, 3000, 10000, 2000), 1.0);
  EXPECT_DOUBLE_EQ(BoardShare(3000, 8000, 3000, 10000, 2000), 0.5);
}

TEST(TimeOffset, BoardShareWithALinearSwitchOfTheScreen) {
  // The screen takes 1 ms to switch: exposure [-1, 1] ms sees the rise 0..1 ms, area 0.5 ms.
  EXPECT_DOUBLE_EQ(BoardShare(0, 0, 5000, 10000, 2000, 1000), 0.25);
  // [4.5, 6.5] ms: 0.5 ms fully shown, then the fall over 5..6 ms (area 0.5 ms).
  EXPECT_DOUBLE_EQ(BoardShare(5500, 0, 5000, 10000, 2000, 1000), 0.5);
  EXPECT_DOUBLE_EQ(BoardShare(2500, 0, 5000, 10000, 2000, 1000), 1.0);
  // The whole visible area per period is the interval's length whatever the switch time.
  double sum = 0;
  for (int k = 0; k < 1000; ++k) sum += BoardShare(10.0 * k + 5, 0, 5000, 10000, 10, 1000);
  EXPECT_NEAR(sum / 1000, 0.5, 1e-9);
}

}  // namespace
}  // namespace saccade::calib
