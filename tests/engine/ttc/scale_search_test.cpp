#include "engine/ttc/scale_search.h"

#include <gtest/gtest.h>

#include "engine/core/event_span.h"
#include "tests/support/motion_generators.h"

namespace saccade::ttc {
namespace {

// A window of events placed by hand: pixel (u, v) of the frame at dt.
motion::WindowEvents HandWindow(const std::vector<std::array<double, 3>>& uvdt, const motion::PixelFrame& f) {
  motion::WindowEvents w;
  w.frame = f;
  for (const auto& [u, v, dt] : uvdt)
    w.push(Eigen::Vector2f(static_cast<float>((u - f.cx) / f.fx), static_cast<float>((v - f.cy) / f.fy)),
           static_cast<float>(dt), 1);
  return w;
}

TEST(TvAffineSharpness, IsTheVarianceOfTheBilinearVotes) {
  const motion::PixelFrame f{100, 100, 10, 10};
  const motion::PixelRoi roi{0, 0, 20, 20};
  // Two events on one pixel centre and one halfway between two pixels: votes 2, 0.5, 0.5.
  const auto w = HandWindow({{4, 5, 0}, {4, 5, 0}, {8.5, 3, 0}}, f);
  TvAffineSharpness s(w, roi);
  const double n = 400, sum = 3, sum_sq = 4 + 0.25 + 0.25;
  EXPECT_NEAR(s({0, 0, 0}), sum_sq / n - (sum / n) * (sum / n), 1e-12);
  // Motion only moves events with dt != 0: the same value under any warp.
  EXPECT_NEAR(s({0.3, -0.2, 2}), sum_sq / n - (sum / n) * (sum / n), 1e-12);
  const auto w2 = HandWindow({{4, 5, 0}, {3, 5, 1}}, f);
  TvAffineSharpness s2(w2, roi);
  // W = p + (a_z p - a_xy) dt: a_xy = (-0.01, 0) moves the dt = 1 event by +1 px onto the first.
  const double stacked = 4 / n - (2 / n) * (2 / n), apart = 2 / n - (2 / n) * (2 / n);
  EXPECT_NEAR(s2({-0.01, 0, 0}), stacked, 1e-9);
  EXPECT_NEAR(s2({0, 0, 0}), apart, 1e-12);
  EXPECT_EQ(s2.evaluations(), 2);
}

TEST(TvAffineSharpness, EventsLeavingTheRoiAreNotCounted) {
  const motion::PixelFrame f{100, 100, 10, 10};
  const auto w = HandWindow({{4, 5, 0}, {18, 5, 1}}, f);
  TvAffineSharpness s(w, {0, 0, 20, 20});
  const double n = 400;
  // a_xy = (-0.05, 0): the second event moves 5 px right, out of the 20 px ROI.
  EXPECT_NEAR(s({-0.05, 0, 0}), 1 / n - (1 / n) * (1 / n), 1e-12);
}

TEST(SharpestScale, FindsTheTrueMagnitudeOfAnOverstatedExpansion) {
  test::LoomingScene sc;
  sc.a_x = 0.02, sc.a_y = -0.01, sc.a_z = 0.8;
  const motion::WindowEvents w = test::LoomingWindow(sc);
  const Eigen::Vector3d truth(sc.a_x, sc.a_y, sc.a_z);
  for (double overstated : {1.3, 1.0, 0.85}) {
    TvAffineSharpness s(w, sc.roi);
    const ScaleSearch r = SharpestScale(s, overstated * truth);
    EXPECT_NEAR(r.scale * overstated, 1.0, 0.03) << overstated;
    EXPECT_FALSE(r.at_edge);
    EXPECT_GE(r.sharpness, r.start);
    EXPECT_EQ(s.evaluations(), 1 + 2 + ScaleSearchOptions{}.iterations);
  }
}

TEST(SharpestScale, KeepsTheEstimateWhenNothingIsSharper) {
  // Events at the reference time: every warp gives the same image, so the estimate stays.
  const auto w = HandWindow({{4, 5, 0}, {7, 2, 0}}, {100, 100, 10, 10});
  TvAffineSharpness s(w, {0, 0, 20, 20});
  const ScaleSearch r = SharpestScale(s, {0, 0, 0.5});
  EXPECT_EQ(r.scale, 1.0);
  ScaleSearchOptions off;
  off.iterations = 0;
  TvAffineSharpness s2(w, {0, 0, 20, 20});
  EXPECT_EQ(SharpestScale(s2, {0, 0, 0.5}, off).scale, 1.0);
  EXPECT_EQ(s2.evaluations(), 1);
}

TEST(SharpestScale, AMaximumAgainstTheBracketsEdgeIsNotApplied) {
  test::LoomingScene sc;
  sc.a_z = 0.8;
  const motion::WindowEvents w = test::LoomingWindow(sc);
  // An estimate 2.5x the truth: the true scale 0.4 lies below the bracket [0.5, 1.3].
  TvAffineSharpness s(w, sc.roi);
  const ScaleSearch r = SharpestScale(s, {0, 0, 2.0});
  EXPECT_TRUE(r.at_edge);
  EXPECT_EQ(r.scale, 1.0);
  EXPECT_EQ(r.sharpness, r.start);
}

TEST(TvAffineSharpness, SubsamplesLargeWindowsEvenly) {
  std::vector<std::array<double, 3>> uvdt;
  for (int k = 0; k < 1000; ++k) uvdt.push_back({static_cast<double>(k % 20), static_cast<double>(k / 50), 0});
  const auto w = HandWindow(uvdt, {100, 100, 10, 10});
  EXPECT_EQ(TvAffineSharpness(w, {0, 0, 20, 20}, 100).events(), 100u);
  EXPECT_EQ(TvAffineSharpness(w, {0, 0, 20, 20}, 3000).events(), 1000u);
}

}  // namespace
}  // namespace saccade::ttc
