// Detection and evaluation benchmarks on one core: DBSCAN region proposals on
// a 33 ms VGA event frame (beside a memcpy of its events), and COCO
// evaluation of 1,000 images with 20 boxes each.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <random>

#include <cmath>
#include <opencv2/core.hpp>

#include "engine/detect/dbscan.h"
#include "engine/detect/obstacle.h"
#include "engine/eval/coco.h"

namespace saccade {
namespace {

// Twelve textured objects sweeping across a 640x480 sensor for 33 ms (each
// vertical edge of their texture firing as it passes a pixel), plus 0.1 Hz
// background activity per pixel: about 8e4 events on 2e4 active pixels.
const std::vector<Event>& VgaWindow() {
  static const std::vector<Event> events = [] {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<Event> ev;
    for (int o = 0; o < 12; ++o) {
      const double w = 30 + 140 * U(rng), h = 30 + 90 * U(rng);
      const double x0 = 40 + 480 * U(rng), y0 = 40 + 320 * U(rng), v = (U(rng) < 0.5 ? -1 : 1) * (0.2 + 0.6 * U(rng));
      const int edges = 2 + static_cast<int>(4 * U(rng));
      for (int t = 0; t < 33333; t += 100) {
        for (int k = 0; k < edges; ++k) {
          const double ex = x0 + v * t / 1000.0 + w * k / (edges - 1);
          for (int y = static_cast<int>(y0); y < static_cast<int>(y0 + h); ++y)
            if (U(rng) < 0.03 && ex >= 0 && ex < 640 && y < 480)
              ev.emplace_back(t, static_cast<uint16_t>(ex), static_cast<uint16_t>(y), static_cast<int8_t>(k % 2));
        }
      }
    }
    const int noise = static_cast<int>(640 * 480 * 0.1 * 0.033333);
    for (int k = 0; k < noise; ++k)
      ev.emplace_back(static_cast<int64_t>(33333 * U(rng)), static_cast<uint16_t>(640 * U(rng)), static_cast<uint16_t>(480 * U(rng)), 1);
    std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t_us < b.t_us; });
    return ev;
  }();
  return events;
}

void BM_DetectMemcpyReference(benchmark::State& state) {
  const auto& ev = VgaWindow();
  std::vector<Event> dst(ev.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), ev.data(), ev.size() * sizeof(Event));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * ev.size() * sizeof(Event)));
  state.counters["events"] = static_cast<double>(ev.size());
}
BENCHMARK(BM_DetectMemcpyReference)->Unit(benchmark::kMillisecond);

// Event frame + DBSCAN (eps 20, minPts 10) + boxes: paper 001's proposal step.
void BM_DbscanVga33ms(benchmark::State& state) {
  const auto& ev = VgaWindow();
  detect::EventClusterer clusterer(640, 480);
  size_t boxes = 0;
  for (auto _ : state) {
    const auto b = clusterer.Run(EventSpan(ev.data(), ev.size()), {});
    boxes = b.size();
    benchmark::DoNotOptimize(b.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * ev.size()));
  state.counters["events"] = static_cast<double>(ev.size());
  state.counters["active_px"] = static_cast<double>(clusterer.active().size());
  state.counters["boxes"] = static_cast<double>(boxes);
}
BENCHMARK(BM_DbscanVga33ms)->Unit(benchmark::kMillisecond);

// 1,000 images, 20 GT boxes and 20 scored detections each (jittered copies and
// misses), three categories, the standard 10 thresholds.
void BM_CocoEval1000x20(benchmark::State& state) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  eval::CocoData d;
  d.category_ids = {1, 2, 3};
  d.category_names = {"car", "person", "cyclist"};
  int64_t id = 1;
  for (int64_t i = 1; i <= 1000; ++i) {
    d.image_ids.push_back(i);
    for (int k = 0; k < 20; ++k) {
      const eval::CocoBox b{600 * U(rng), 400 * U(rng), 10 + 150 * U(rng), 10 + 100 * U(rng)};
      const int64_t cat = 1 + k % 3;
      d.gt.push_back({id++, i, cat, b, b.w * b.h, false});
      const double j = U(rng) < 0.8 ? 0.1 : 2.0;  // 80 % near hits, 20 % misses
      d.dt.push_back({i, cat, {b.x + j * b.w * (U(rng) - 0.5), b.y + j * b.h * (U(rng) - 0.5), b.w, b.h}, U(rng)});
    }
  }
  for (auto _ : state) {
    auto ev = eval::EvaluateCoco(d);
    benchmark::DoNotOptimize(ev->stats.data());
  }
  state.counters["AP"] = eval::EvaluateCoco(d)->stats[0];
  state.counters["boxes"] = static_cast<double>(d.gt.size() + d.dt.size());
}
BENCHMARK(BM_CocoEval1000x20)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace saccade

namespace saccade {
namespace {

// One 10 ms window of a DAVIS346-sized camera (fx 255) rotating at 0.3 rad/s
// and moving at 1 m/s before a textured wall 3 m away, with a ball 20 px
// across crossing at 2 px/ms: about 4,000 events.
struct DroneWindow {
  CameraModel cam{346, 260, 255.0, 255.0, 172.5, 129.5};
  std::vector<Event> events;
  cv::Mat depth;
  Eigen::Vector3d omega{0.0, 0.3, 0.0}, velocity{0.0, 0.0, 1.0};
};

const DroneWindow& TheDroneWindow() {
  static const DroneWindow win = [] {
    DroneWindow d;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(0, 1);
    d.depth = cv::Mat(260, 346, CV_32F, cv::Scalar(3.0f));
    for (int t = 0; t < 10000; t += 50) {
      for (int k = 0; k < 12; ++k) {  // background edges drifting with the rotation
        const int x = (20 + 28 * k + t / 130) % 346;
        for (int y = 0; y < 260; y += 2)
          if (U(rng) < 0.012) d.events.emplace_back(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), 1);
      }
      const double bx = 60 + 2.0 * t / 1000, by = 120;
      for (int a = 0; a < 24; ++a) {  // the ball's rim
        const double ang = 2 * M_PI * a / 24;
        if (U(rng) < 0.6)
          d.events.emplace_back(t, static_cast<uint16_t>(bx + 10 * std::cos(ang)), static_cast<uint16_t>(by + 10 * std::sin(ang)), 0);
      }
    }
    return d;
  }();
  return win;
}

// Paper 002's per-window pipeline, cut after stage N: 1 compensation, 2 + MREQ
// image, 3 + threshold, 4 + mean filter and opening, 5 + Algorithm 1 and the
// contrast test (the whole window).
void BM_MreqWindow346x260(benchmark::State& state) {
  cv::setNumThreads(1);
  const DroneWindow& d = TheDroneWindow();
  const EventSpan ev(d.events.data(), d.events.size());
  detect::EgoMotionWarper warper(d.cam);
  std::vector<detect::WarpedEvent> warped;
  std::vector<uint8_t> queue;
  cv::Mat t_image, thr, img;
  detect::FilterWorkspace ws;
  const detect::ObstacleParams p;
  const int64_t stages = state.range(0);
  std::optional<cv::Rect2d> roi;
  for (auto _ : state) {
    warper.Warp(ev, 0, d.omega, d.velocity, d.depth, true, &warped);
    cv::Rect active;
    if (stages >= 2) detect::MreqImage(warped, 346, 260, p.queue_k, 0, &t_image, &queue, &active);
    if (stages >= 3) detect::NormaliseAndThreshold(t_image, active, &thr);
    if (stages >= 4) detect::Denoise(thr, p.mean_filter, p.opening, active, &ws, &img);
    if (stages >= 5) {
      roi = detect::MomentsRoi(img, p.moment_iterations, p.min_roi_area_px);
      if (roi && detect::RoiContrast(img, *roi) < p.min_contrast) roi.reset();
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * d.events.size()));
  state.counters["events"] = static_cast<double>(d.events.size());
  if (stages >= 5) state.counters["roi_x"] = roi ? roi->x : -1;  // the ball is at x = 60..100
}
BENCHMARK(BM_MreqWindow346x260)->DenseRange(1, 5)->Unit(benchmark::kMillisecond);

void BM_MreqMemcpyReference(benchmark::State& state) {
  const DroneWindow& d = TheDroneWindow();
  std::vector<Event> dst(d.events.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), d.events.data(), d.events.size() * sizeof(Event));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * d.events.size() * sizeof(Event)));
}
BENCHMARK(BM_MreqMemcpyReference)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace saccade
