// Blinking-board views from events: masks per flash period, still intervals, and
// corners found on the majority mask where the synthetic board's corners are.
#include "calibration/blink.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace saccade::calib {
namespace {

constexpr int kW = 320, kH = 240, kSquare = 20;

// A 10x7-square board (9x6 inner corners) whose top-left square corner is at (ox, oy).
bool Dark(int x, int y, double ox, double oy) {
  const double u = (x + 0.5 - ox) / kSquare, v = (y + 0.5 - oy) / kSquare;
  if (u < 0 || v < 0 || u >= 10 || v >= 7) return false;
  return (static_cast<int>(u) + static_cast<int>(v)) % 2 == 0;
}

// Still at (40, 30) for 0.4 s, moving 3 px per period for 0.2 s, still at (70, 60) for 0.4 s.
std::vector<Event> Recording() {
  std::vector<Event> ev;
  const int64_t period = 10000;
  for (int64_t t0 = 0; t0 < 1000000; t0 += period) {
    double ox = 40, oy = 30;
    if (t0 >= 400000 && t0 < 600000) ox = oy = 40 + 3.0 * static_cast<double>(t0 - 400000) / period * 0.5;
    if (t0 >= 600000) ox = 70, oy = 60;
    for (int phase = 0; phase < 2; ++phase)  // the board appears (OFF), then white again (ON)
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
          if (Dark(x, y, ox, oy))
            ev.emplace_back(t0 + 1000 + phase * 5000 + (x + y) % 50, static_cast<uint16_t>(x), static_cast<uint16_t>(y),
                            static_cast<int8_t>(phase));
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t_us < b.t_us; });
  return ev;
}

TEST(Blink, MasksStillIntervalsAndCorners) {
  const auto ev = Recording();
  BlinkOptions o;
  o.period_us = 10000;
  const auto frames = BlinkFrames(EventSpan(ev.data(), ev.size()), kW, kH, o);
  // Windows start at the quiet phase between the switch back to white (6 ms) and the next switch to the board.
  ASSERT_GE(frames.size(), 100u);
  ASSERT_LE(frames.size(), 101u);
  EXPECT_TRUE(frames[5].usable);
  EXPECT_EQ(frames[5].blinking, 35 * kSquare * kSquare);  // 35 dark squares of 20x20 px
  EXPECT_EQ(frames[5].one_polarity, 0);
  const auto stills = StillIntervals(frames, o);
  ASSERT_EQ(stills.size(), 2u);
  // The moves begin and end within a few periods of 0.4 s / 0.6 s.
  EXPECT_LE(stills[0].t0_us, 10000);
  EXPECT_NEAR(stills[0].t1_us, 400000, 20000);
  EXPECT_NEAR(stills[1].t0_us, 600000, 30000);
  EXPECT_GE(stills[1].t1_us, 990000);
  const auto board = *CheckerboardOptions::Parse("9x6", 1.0);
  for (size_t s = 0; s < 2; ++s) {
    const CornerView v = DetectCorners(EventViewImage(frames, stills[s], 3), board, Detector::kAuto, "still");
    ASSERT_TRUE(v.found) << s;
    const double o0 = s == 0 ? 40 : 70, o1 = s == 0 ? 30 : 60;
    // Inner corners at (ox + (i + 1) * 20 - 0.5, ...) in pixel-centre coordinates, either end first.
    const cv::Point2f first(static_cast<float>(o0 + kSquare - 0.5), static_cast<float>(o1 + kSquare - 0.5));
    const cv::Point2f last(static_cast<float>(o0 + 9 * kSquare - 0.5), static_cast<float>(o1 + 6 * kSquare - 0.5));
    const bool forward = cv::norm(v.corners.front() - first) < cv::norm(v.corners.front() - last);
    EXPECT_LT(cv::norm(v.corners.front() - (forward ? first : last)), 0.6) << s;
    EXPECT_LT(cv::norm(v.corners.back() - (forward ? last : first)), 0.6) << s;
  }
}

TEST(Blink, NoPatternIsAClearError) {
  std::vector<Event> ev;
  for (int i = 0; i < 1000; ++i) ev.emplace_back(i * 1000, 5, 5, 1);  // one pixel, one polarity
  const auto board = *CheckerboardOptions::Parse("9x6", 1.0);
  BlinkOptions o;
  const auto r = ExtractPosePairs(EventSpan(ev.data(), ev.size()), kW, kH, nullptr, board, o, Detector::kAuto);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no still interval"), std::string::npos);
  EXPECT_NE(r.status().message().find("--blink-period-us"), std::string::npos);
}

}  // namespace
}  // namespace saccade::calib
