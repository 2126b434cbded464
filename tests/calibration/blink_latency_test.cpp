// Board corners from the timing of a blinking board's events: a synthetic screen
// whose light changes linearly over a 1 ms transition, seen by pixels that fire
// once per switch when their log intensity has changed by the threshold.
#include "calibration/blink_latency.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "calibration/event_only.h"

namespace saccade::calib {
namespace {

constexpr int kW = 160, kH = 120, kCols = 7, kRows = 5;  // squares; 6x4 inner corners
constexpr double kSquare = 14.0, kAngle = 0.07, kOx = 31.37, kOy = 22.81;
constexpr double kThreshold = 0.15, kDarkRatio = 0.05;

// Continuous image coordinates (pixel (x, y) covers [x, x + 1) x [y, y + 1)) of board point (u, v) in squares.
cv::Point2d BoardToImage(double u, double v) {
  const double c = std::cos(kAngle), s = std::sin(kAngle);
  return {kOx + kSquare * (c * u - s * v), kOy + kSquare * (s * u + c * v)};
}

bool DarkAt(double x, double y) {
  const double c = std::cos(kAngle), s = std::sin(kAngle);
  const double dx = (x - kOx) / kSquare, dy = (y - kOy) / kSquare;
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  if (u < 0 || v < 0 || u >= kCols || v >= kRows) return false;
  return (static_cast<int>(u) + static_cast<int>(v)) % 2 == 0;
}

// The share of the pixel the flashing squares cover, from 8x8 samples.
double Coverage(int x, int y) {
  int n = 0;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) n += DarkAt(x + (i + 0.5) / 8, y + (j + 0.5) / 8);
  return n / 64.0;
}

// 30 flash periods of 10 ms: the board appears at 1 ms (OFF events), goes at 6 ms (ON events), each
// switch a linear change of the squares' light over 1 ms. A pixel covered by a share a of a square has
// changed its log intensity by the threshold C when a (1 - dark) r = 1 - exp(-C) at the transition's
// fraction r; it fires 50 us after that (its response), with a few microseconds of deterministic
// jitter; plus background events.
std::vector<Event> Recording() {
  std::vector<Event> ev;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double a = Coverage(x, y);
      const double r = (1.0 - std::exp(-kThreshold)) / std::max(1e-9, a * (1.0 - kDarkRatio));
      if (r > 1.0) continue;  // never reaches the threshold
      const double delay = 50 + 1000 * r;
      for (int k = 0; k < 30; ++k)
        for (int phase = 0; phase < 2; ++phase) {
          const int jitter = static_cast<int>((x * 7 + y * 13 + k * 5 + phase * 3) % 9) - 4;
          ev.emplace_back(k * 10000 + 1000 + phase * 5000 + static_cast<int64_t>(delay) + jitter, static_cast<uint16_t>(x),
                          static_cast<uint16_t>(y), static_cast<int8_t>(phase));
        }
    }
  for (int i = 0; i < 300; ++i)
    ev.emplace_back(i * 997 % 300000, static_cast<uint16_t>(i * 37 % kW), static_cast<uint16_t>(i * 53 % kH),
                    static_cast<int8_t>(i % 2));
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t_us < b.t_us; });
  return ev;
}

// RMS distance of the found corners to the true ones (in OpenCV's pixel-centre coordinates), either end first.
double RmsToTruth(const std::vector<cv::Point2f>& found) {
  std::vector<cv::Point2f> truth;
  for (int j = 1; j < kRows; ++j)
    for (int i = 1; i < kCols; ++i) {
      const cv::Point2d p = BoardToImage(i, j) - cv::Point2d(0.5, 0.5);
      truth.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    }
  EXPECT_EQ(found.size(), truth.size());
  if (found.size() != truth.size()) return 1e9;
  double direct = 0, reversed = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    direct += cv::norm(found[k] - truth[k]) * cv::norm(found[k] - truth[k]);
    reversed += cv::norm(found[truth.size() - 1 - k] - truth[k]) * cv::norm(found[truth.size() - 1 - k] - truth[k]);
  }
  return std::sqrt(std::min(direct, reversed) / static_cast<double>(truth.size()));
}

TEST(BlinkLatency, TheDelaysGradeTheEdgesAndPlaceTheCornersWithinAFewHundredthsOfAPixel) {
  const auto ev = Recording();
  const EventSpan span(ev.data(), ev.size());
  BlinkOptions o;
  o.period_us = 10000;
  o.min_blinking_pixels = 500;
  const auto frames = BlinkFrames(span, kW, kH, o);
  const auto stills = StillIntervals(frames, o);
  ASSERT_EQ(stills.size(), 1u);
  const BlinkDelays delays = MeasureBlinkDelays(span, kW, kH, frames, stills[0]);
  ASSERT_FALSE(delays.empty());
  // A covered pixel reaches the threshold at r = 0.147 of the transition, one barely covered enough at
  // r = 1: the median delay after the onset is about 0, the 99th percentile a few hundred us (at most 850).
  EXPECT_NEAR(delays.median_us, 0, 10);
  EXPECT_GT(delays.late_us, 300);
  EXPECT_LT(delays.late_us, 850);
  const cv::Mat latency = LatencyImage(delays, 0.1);
  ASSERT_EQ(latency.size(), cv::Size(kW, kH));
  // Inside a flashing square: dark; the steady white: white; a pixel half covered: grey.
  const cv::Point2d inside = BoardToImage(0.5, 0.5), outside = BoardToImage(1.5, 0.5);
  EXPECT_LT(latency.at<uchar>(static_cast<int>(inside.y), static_cast<int>(inside.x)), 10);
  EXPECT_EQ(latency.at<uchar>(static_cast<int>(outside.y), static_cast<int>(outside.x)), 255);
  int grey = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double a = Coverage(x, y);
      if (a > 0.4 && a < 0.6) {
        EXPECT_GT(latency.at<uchar>(y, x), 60) << x << "," << y << " covered " << a;
        EXPECT_LT(latency.at<uchar>(y, x), 220) << x << "," << y << " covered " << a;
        ++grey;
      }
    }
  EXPECT_GT(grey, 30);

  // The share image is binary here (every firing pixel fired in every period): its corners are off by
  // about a quarter of a pixel. Refined on the latency image at the best lead tried they are within
  // 0.06 px, what cornerSubPix gives on the exact coverage image (0.052 px); a lead far from the
  // transition's true one bends the grading and does worse, which is why the calibration tries several.
  const auto board = *CheckerboardOptions::Parse("6x4", 1.0);
  const CornerView v =
      DetectBoardInBlinkImage(BlinkBoardImage(span, kW, kH, frames, stills[0]), board, Detector::kAuto, "v");
  ASSERT_TRUE(v.found);
  const double share_rms = RmsToTruth(v.corners);
  EXPECT_GT(share_rms, 0.1);
  double best = 1e9, worst = 0;
  for (double lead : LatencyLeads()) {
    std::vector<cv::Point2f> corners = v.corners;
    ASSERT_TRUE(RefineCornersByLatency(LatencyImage(delays, lead), cv::Size(6, 4), &corners));
    const double rms = RmsToTruth(corners);
    best = std::min(best, rms);
    worst = std::max(worst, rms);
  }
  EXPECT_LT(best, 0.06);
  EXPECT_LT(best, share_rms / 3);
  EXPECT_GT(worst, 2 * best);
}

TEST(BlinkLatency, NoFiringPixelsGiveNoImageAndNoRefinement) {
  std::vector<Event> ev;
  for (int i = 0; i < 1000; ++i) ev.emplace_back(i * 100, 5, 5, static_cast<int8_t>(i % 2));
  const EventSpan span(ev.data(), ev.size());
  BlinkOptions o;
  o.period_us = 10000;
  const auto frames = BlinkFrames(span, kW, kH, o);
  StillInterval all;
  for (size_t k = 0; k < frames.size(); ++k) all.frames.push_back(k);
  const BlinkDelays delays = MeasureBlinkDelays(span, kW, kH, frames, all);
  EXPECT_TRUE(delays.empty());
  const cv::Mat latency = LatencyImage(delays, 0.1);
  EXPECT_TRUE(latency.empty());
  std::vector<cv::Point2f> corners(24, cv::Point2f(10, 10));
  EXPECT_FALSE(RefineCornersByLatency(latency, cv::Size(6, 4), &corners));
  EXPECT_EQ(corners[0], cv::Point2f(10, 10));
}

}  // namespace
}  // namespace saccade::calib
