#include "engine/repr/linear_time_surface.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <cstring>
#include <optional>
#include <random>
#include <tuple>

#include "engine/repr/bilateral.h"
#include "tests/support/motion_generators.h"

namespace saccade::repr {
namespace {

// A window of a looming scene with bursts (several events per pixel, of both
// polarities), and the same events in time order instead of by row.
struct Windows {
  motion::WindowEvents by_row, by_time;
  motion::PixelRoi roi;
};

// The same events stably sorted by time (recording order).
motion::WindowEvents InTimeOrder(const motion::WindowEvents& w) {
  std::vector<size_t> order(w.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return w.dt[a] > w.dt[b]; });
  motion::WindowEvents t = w;
  for (size_t k = 0; k < order.size(); ++k) {
    t.x[k] = w.x[order[k]];
    t.y[k] = w.y[order[k]];
    t.dt[k] = w.dt[order[k]];
    t.polarity[k] = w.polarity[order[k]];
    t.col[k] = w.col[order[k]];
    t.row[k] = w.row[order[k]];
  }
  return t;
}

Windows Looming() {
  test::LoomingScene scene;
  scene.a_z = 1.0;
  scene.rings = 20;
  scene.repeats = 3;
  const std::vector<Event> events = test::LoomingEvents(scene);
  const motion::Undistorter und(320, 240, scene.frame);
  Windows w;
  w.roi = scene.roi;
  w.by_row = motion::MakeWindow(EventSpan(events.data(), events.size()), und, scene.t_ref_us);
  // The scene's events are all OFF: make every third ON, so that polarity selection matters.
  for (size_t k = 0; k < w.by_row.size(); k += 3) w.by_row.polarity[k] = 1;
  w.by_time = InTimeOrder(w.by_row);
  return w;
}

bool Identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

TEST(LinearTimeSurface, TheIndexPassGathersTheSameSurfaceAsTheScatter) {
  const Windows w = Looming();
  ASSERT_GT(w.by_row.size(), 100000u);
  for (const PolaritySelect p : {PolaritySelect::kOff, PolaritySelect::kOn, PolaritySelect::kBoth}) {
    LtsOptions o;
    o.polarity = p;
    const LinearTimeSurface ref = BuildLinearTimeSurface(w.by_row, w.roi, o);
    for (const motion::WindowEvents* ev : {&w.by_row, &w.by_time}) {
      std::optional<motion::PixelEventIndex> index;
      const LinearTimeSurface s = BuildLinearTimeSurface(*ev, w.roi, o, &index);
      ASSERT_TRUE(index.has_value());
      EXPECT_TRUE(Identical(s.raw, ref.raw)) << static_cast<int>(p);
      EXPECT_TRUE(Identical(s.count, ref.count)) << static_cast<int>(p);
      EXPECT_TRUE(Identical(s.smoothed, ref.smoothed)) << static_cast<int>(p);
    }
    EXPECT_GT(cv::countNonZero(ref.count), 1000);
  }
}

TEST(LinearTimeSurface, TheIndexHoldsEachPixelsEventsInTimeOrderWhateverTheInputOrder) {
  // By row, long rows are placed in four interleaved segments; in time order, the
  // general counting sort runs. Both must give the same lists.
  const Windows w = Looming();
  const motion::PixelEventIndex a(w.by_row, w.roi), b(w.by_time, w.roi);
  size_t events = 0;
  for (int v = 0; v < w.roi.height(); ++v)
    for (int u = 0; u < w.roi.width(); ++u) {
      const std::vector<float> la(a.begin(u, v), a.end(u, v)), lb(b.begin(u, v), b.end(u, v));
      ASSERT_EQ(la, lb) << u << "," << v;
      ASSERT_TRUE(std::is_sorted(la.begin(), la.end())) << u << "," << v;
      events += la.size();
    }
  EXPECT_GT(events, 100000u);
}

// Times on a microsecond grid a few microseconds around t_ref: many events exactly at
// t_ref, equal distances before and after it, pixels with events on one side only,
// both polarities, and columns and rows outside the ROI.
motion::WindowEvents Crowded(unsigned seed, int events) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> col(-2, 17), row(-1, 7), us(-6, 6), pol(0, 1);
  motion::WindowEvents w;
  w.frame = {1, 1, 0, 0};
  w.span_s = 12e-6;
  for (int k = 0; k < events; ++k) {
    const int c = col(rng), r = row(rng);
    w.push(Eigen::Vector2f(static_cast<float>(c), static_cast<float>(r)), static_cast<float>(us(rng) * 1e-6),
           pol(rng) ? int8_t{1} : int8_t{-1});
  }
  // Recording order: by time; then by row as MakeWindow leaves them.
  motion::WindowEvents t = InTimeOrder(w);
  motion::SortByRow(&t);
  return t;
}

TEST(LinearTimeSurface, TheIndexPassBreaksTiesAndHandlesTRefAsTheScatterDoes) {
  const motion::PixelRoi roi{1, 1, 15, 6};
  int at_t_ref = 0, before = 0, only_after = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    // Many events per pixel (ties, t_ref itself) and few (one side of t_ref only).
    const motion::WindowEvents ev = Crowded(seed, seed % 2 ? 4000 : 200);
    for (const PolaritySelect p : {PolaritySelect::kOff, PolaritySelect::kOn, PolaritySelect::kBoth}) {
      LtsOptions o;
      o.polarity = p;
      o.smooth = false;
      const LinearTimeSurface ref = BuildLinearTimeSurface(ev, roi, o);
      std::optional<motion::PixelEventIndex> index;
      const LinearTimeSurface s = BuildLinearTimeSurface(ev, roi, o, &index);
      ASSERT_TRUE(Identical(s.raw, ref.raw)) << seed << " " << static_cast<int>(p);
      ASSERT_TRUE(Identical(s.count, ref.count)) << seed << " " << static_cast<int>(p);
      // Both sides of t_ref and t_ref itself (stored as 1e-10) occur.
      at_t_ref += cv::countNonZero(ref.raw == 1e-10f);
      before += cv::countNonZero(ref.raw < 0);
      only_after += cv::countNonZero((ref.raw > 1e-9f) & (ref.count > 0));
      // Every event of the ROI is in the index, in time order.
      size_t events = 0;
      for (int v = 0; v < roi.height(); ++v)
        for (int u = 0; u < roi.width(); ++u) {
          ASSERT_TRUE(std::is_sorted(index->begin(u, v), index->end(u, v)));
          events += static_cast<size_t>(index->end(u, v) - index->begin(u, v));
        }
      size_t inside = 0;
      for (size_t k = 0; k < ev.size(); ++k) inside += roi.contains(ev.col[k], ev.row[k]);
      EXPECT_EQ(events, inside);
    }
  }
  EXPECT_GT(at_t_ref, 10);
  EXPECT_GT(before, 10);
  EXPECT_GT(only_after, 10);
}

TEST(Bilateral, RowPairsInRegistersGiveTheSameBits) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> U(-0.1f, 0.1f);
  int compared = 0;
  for (const int width : {5, 8, 9, 15, 16, 17, 31, 64, 83, 281}) {
    cv::Mat img(23, width, CV_32F);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) img.at<float>(y, x) = ((x / 5 + y / 3) % 4 == 0) ? 0.1f : U(rng);
    for (const auto& [d, sr, ss] : {std::tuple{3, 0.1, 1.0}, std::tuple{5, 0.1, 1.0}, std::tuple{7, 0.02, 2.0},
                                    std::tuple{9, 0.05, 3.0}, std::tuple{0, 0.05, 1.5}}) {
      cv::Mat general, registers;
      detail::BilateralFilter(img, general, d, sr, ss, false);
      detail::BilateralFilter(img, registers, d, sr, ss, true);
      ASSERT_EQ(general.size(), registers.size());
      ASSERT_EQ(0, std::memcmp(general.data, registers.data, general.total() * sizeof(float)))
          << width << " " << d << " " << sr << " " << ss;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 50);
}

TEST(Bilateral, AgreesWithOpenCvToFloatRounding) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> U(-0.1f, 0.1f);
  // A time-surface-like image: smooth ramps, noise, and patches of the empty value.
  cv::Mat img(61, 83, CV_32F);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<float>(y, x) = ((x / 9 + y / 7) % 3 == 0) ? 0.1f : 0.002f * (x - 40) + 0.1f * U(rng) * 0.05f;
  for (const auto& [d, sr, ss] : {std::tuple{5, 0.1, 1.0}, std::tuple{7, 0.02, 2.0}, std::tuple{3, 0.5, 0.7},
                                  std::tuple{0, 0.05, 1.5}}) {
    cv::Mat ref, own;
    cv::bilateralFilter(img, ref, d, sr, ss);
    BilateralFilter(img, own, d, sr, ss);
    ASSERT_EQ(own.size(), img.size());
    EXPECT_LT(cv::norm(own, ref, cv::NORM_INF), 2e-6) << d << " " << sr << " " << ss;
    // And it smooths: not the input.
    EXPECT_GT(cv::norm(own, img, cv::NORM_INF), 1e-3);
  }
  // Image narrower than a vector of lanes, and a constant one.
  cv::Mat small(3, 2, CV_32F, cv::Scalar(0.05f)), out;
  small.at<float>(1, 1) = -0.05f;
  cv::Mat ref;
  cv::bilateralFilter(small, ref, 5, 0.1, 1.0);
  BilateralFilter(small, out, 5, 0.1, 1.0);
  EXPECT_LT(cv::norm(out, ref, cv::NORM_INF), 2e-6);
}

}  // namespace
}  // namespace saccade::repr
