#include "engine/motion/normal_flow.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace saccade::motion {
namespace {

// A straight edge moving at `speed` px/s along direction `angle` through the
// pixel grid: each pixel fires once, when the edge passes its centre.
WindowEvents MovingEdge(double angle, double speed, double outlier_fraction, unsigned seed) {
  WindowEvents w;
  w.frame = {1, 1, 0, 0};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const double c = std::cos(angle), s = std::sin(angle);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      double t = ((x - 20) * c + (y - 20) * s) / speed;  // t - t_ref
      if (U(rng) < outlier_fraction) t += (U(rng) - 0.5) * 0.02;
      w.push(Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y)), static_cast<float>(-t), -1);
    }
  w.span_s = 0.2;
  return w;
}

TEST(NormalFlow, PlaneFitRecoversTheEdgeVelocity) {
  for (const int radius : {2, 3, 4})
    for (double angle : {0.0, 0.7, 2.0, -2.5}) {
      const WindowEvents w = MovingEdge(angle, 250, 0, 1);
      const PixelEventIndex index(w, {0, 0, 40, 40});
      NormalFlowOptions o;
      o.radius_px = radius;
      const auto f = FitNormalFlow(index, 20, 20, 0.0, 1.0 / 250, o);
      ASSERT_TRUE(f.has_value()) << angle;
      EXPECT_NEAR(f->nx, 250 * std::cos(angle), 1e-3) << angle << " r " << radius;
      EXPECT_NEAR(f->ny, 250 * std::sin(angle), 1e-3) << angle << " r " << radius;
      EXPECT_NEAR(f->t, 0.0, 1e-9);
      EXPECT_EQ(f->events, (2 * radius + 1) * (2 * radius + 1));
    }
}

// A hot pixel in the window (3000 events, most outside the time band) makes its
// row's run longer than the fit's stack buffers; its in-band events still count.
TEST(NormalFlow, AHotPixelsLongRunIsGatheredToo) {
  WindowEvents w = MovingEdge(0.7, 250, 0, 1);
  const WindowEvents clean = w;
  for (int k = 0; k < 3000; ++k)  // evenly from -0.1 to 0.1 s
    w.push(Eigen::Vector2f(22.f, 20.f), static_cast<float>(-0.1 + 0.2 * k / 3000.0), -1);
  const PixelEventIndex index(w, {0, 0, 40, 40}), clean_index(clean, {0, 0, 40, 40});
  const auto f = FitNormalFlow(index, 20, 20, 0.0, 1.0 / 250);
  const auto g = FitNormalFlow(clean_index, 20, 20, 0.0, 1.0 / 250);
  ASSERT_TRUE(f.has_value());
  ASSERT_TRUE(g.has_value());
  // The band is +-6 px of crossing time, 0.024 s: events 1140 to 1860 of the hot pixel's fall in it.
  EXPECT_EQ(f->events, 49 + 721);  // the default 7x7 window
  EXPECT_EQ(g->events, 49);
}

TEST(NormalFlow, RobustToOutliers) {
  const WindowEvents w = MovingEdge(0.4, 150, 0.15, 2);
  const PixelEventIndex index(w, {0, 0, 40, 40});
  const auto f = FitNormalFlow(index, 20, 20, 0.0, 1.0 / 150);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(std::hypot(f->nx, f->ny), 150, 3);
  EXPECT_NEAR(std::atan2(f->ny, f->nx), 0.4, 0.02);
}

// Parallel edges `period` px apart moving at `speed` px/s over a window of span_s:
// a slowly moving texture, each pixel crossed by several edges.
WindowEvents MovingStripes(double angle, double speed, double period, double span_s) {
  WindowEvents w;
  w.frame = {1, 1, 0, 0};
  const double c = std::cos(angle), s = std::sin(angle);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x)
      for (int k = -40; k <= 40; ++k) {
        const double t = ((x - 20) * c + (y - 20) * s - k * period) / speed;  // t - t_ref
        if (std::fabs(t) <= span_s / 2)
          w.push(Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y)), static_cast<float>(-t), -1);
      }
  w.span_s = span_s;
  SortByRow(&w);
  return w;
}

TEST(NormalFlow, ConsensusFitRecoversAnEdgeExactly) {
  for (const int radius : {3, 4})
    for (double angle : {0.0, 0.7, 2.0, -2.5}) {
      const WindowEvents w = MovingEdge(angle, 250, 0, 1);
      const PixelEventIndex index(w, {0, 0, 40, 40});
      NormalFlowOptions o;
      o.radius_px = radius;
      const auto f = FitNormalFlowConsensus(index, 20, 20, 0.0, w.span_s, o);
      ASSERT_TRUE(f.has_value()) << angle;
      EXPECT_NEAR(f->nx, 250 * std::cos(angle), 1e-2) << angle << " r " << radius;
      EXPECT_NEAR(f->ny, 250 * std::sin(angle), 1e-2) << angle << " r " << radius;
      EXPECT_NEAR(f->t, 0.0, 1e-6);
      EXPECT_EQ(f->events, (2 * radius + 1) * (2 * radius + 1));
    }
}

// Edges 4 px apart moving 12 px over the window: every pixel is crossed three times.
// The consensus fit finds the one edge through the centre; the time-band fit's band
// (6 px of crossing time) takes in the neighbouring edges' events as well.
TEST(NormalFlow, ConsensusFitFollowsOneOfSeveralEdgesCrossingEachPixel) {
  for (double angle : {0.3, 1.9}) {
    const WindowEvents w = MovingStripes(angle, 24, 4, 0.5);
    const PixelEventIndex index(w, {0, 0, 40, 40});
    NormalFlowOptions o;
    o.radius_px = 4;
    const auto f = FitNormalFlowConsensus(index, 20, 20, 0.0, w.span_s, o);
    ASSERT_TRUE(f.has_value()) << angle;
    EXPECT_NEAR(std::hypot(f->nx, f->ny), 24, 0.05) << angle;
    EXPECT_NEAR(std::atan2(f->ny, f->nx), angle, 1e-3) << angle;
    EXPECT_NEAR(f->t, 0.0, 1e-4) << angle;
    // 243 events in the window, more than the 192 samples taken: every second one is used.
    EXPECT_GE(f->events, 36) << angle;
    const auto band = FitNormalFlow(index, 20, 20, 0.0, 1.0 / 24, o);
    if (band) {
      EXPECT_GT(std::fabs(std::hypot(band->nx, band->ny) - 24), 1.0) << angle;
    }
  }
}

// A slow edge seen sparsely, as a landing camera's texture is: 10 px/s over a 0.5 s
// window, so it sweeps 5 px; half the pixels fire, once, where the edge passes them
// within +-0.6 px. The window's other events are few, and a plane through the
// centre's event and its neighbours along the edge, nearly flat in time, must not
// win over the edge's own. Measured, the mean speed of the 25 central fits: 10.5-11.5
// px/s; scored without the mixture, 11.6-12.6 px/s.
TEST(NormalFlow, ConsensusFitKeepsASparseSlowEdgesSpeed) {
  for (double angle : {0.2, 1.3, 2.6}) {
    WindowEvents w;
    w.frame = {1, 1, 0, 0};
    const double c = std::cos(angle), s = std::sin(angle), speed = 10, span = 0.5;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0, 1);
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) {
        const double jitter = (U(rng) - 0.5) * 1.2;
        const double t = ((x - 20) * c + (y - 20) * s + jitter) / speed;  // t - t_ref
        if (U(rng) < 0.5 && std::fabs(t) <= span / 2)
          w.push(Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y)), static_cast<float>(-t), -1);
      }
    w.span_s = span;
    SortByRow(&w);
    const PixelEventIndex index(w, {0, 0, 40, 40});
    NormalFlowOptions o;
    o.radius_px = 4;
    int fits = 0;
    double sum = 0;
    for (int v = 18; v <= 22; ++v)
      for (int u = 18; u <= 22; ++u) {
        const auto f = FitNormalFlowConsensus(index, u, v, 0.0, w.span_s, o);
        if (!f) continue;
        ++fits;
        sum += std::hypot(f->nx, f->ny);
      }
    ASSERT_GE(fits, 5) << angle;
    EXPECT_NEAR(sum / fits, speed, 0.15 * speed) << angle;
  }
}

TEST(NormalFlow, RecrossedShareTellsOutlinesFromSlowTexture) {
  const WindowEvents edge = MovingEdge(0.7, 250, 0, 1);  // one event per pixel
  EXPECT_DOUBLE_EQ(PixelEventIndex(edge, {0, 0, 40, 40}).RecrossedShare(edge.span_s), 0.0);
  const WindowEvents stripes = MovingStripes(0.7, 24, 4, 0.5);  // three crossings 1/6 s apart
  EXPECT_DOUBLE_EQ(PixelEventIndex(stripes, {0, 0, 40, 40}).RecrossedShare(stripes.span_s), 1.0);
}

TEST(NormalFlow, RejectsTooFewEventsBordersAndFlatFits) {
  const WindowEvents w = MovingEdge(0.0, 250, 0, 3);
  const PixelEventIndex index(w, {0, 0, 40, 40});
  EXPECT_FALSE(FitNormalFlow(index, 2, 20, 0.0, 1.0 / 250).has_value());  // window leaves the ROI
  NormalFlowOptions strict;
  strict.min_events = 100;
  EXPECT_FALSE(FitNormalFlow(index, 20, 20, 0.0, 1.0 / 250, strict).has_value());
  NormalFlowOptions slow;
  slow.max_speed_px_s = 100;
  EXPECT_FALSE(FitNormalFlow(index, 20, 20, 0.0, 1.0 / 250, slow).has_value());
}

TEST(NormalFlow, IndexBucketsEventsByPixel) {
  WindowEvents w;
  w.frame = {1, 1, 0, 0};
  w.push({3.2f, 4.4f}, 0.01f, 1);
  w.push({2.8f, 3.6f}, 0.02f, -1);
  w.push({9.0f, 9.0f}, 0.03f, -1);  // outside
  const PixelEventIndex index(w, {1, 1, 6, 6});
  ASSERT_EQ(index.end(2, 3) - index.begin(2, 3), 2);
  EXPECT_FLOAT_EQ(index.begin(2, 3)[0], -0.02f);  // in time order
  EXPECT_FLOAT_EQ(index.begin(2, 3)[1], -0.01f);
  EXPECT_EQ(index.end(0, 0) - index.begin(0, 0), 0);
}

}  // namespace
}  // namespace saccade::motion
