// TTC and CMax benchmarks on one core with 2e5 events in the box (a synthetic
// looming window with exactly known motion), beside a memcpy of the same events.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <opencv2/core.hpp>

#include "engine/motion/cmax.h"
#include "engine/repr/linear_time_surface.h"
#include "engine/ttc/ettc.h"
#include "tests/support/motion_generators.h"

namespace saccade {
namespace {

struct Window {
  test::LoomingScene scene;
  std::vector<Event> events;
  motion::WindowEvents w;
};

// About 2e5 events in a 280x220 box, TTC 1 s, over 0.2 s.
const Window& TheWindow() {
  static const Window win = [] {
    cv::setNumThreads(1);
    Window x;
    x.scene.a_x = 0.02;
    x.scene.a_y = -0.01;
    x.scene.a_z = 1.0;
    x.scene.rings = 30;
    x.scene.repeats = 3;
    x.events = test::LoomingEvents(x.scene);
    const motion::Undistorter und(320, 240, x.scene.frame);
    x.w = motion::MakeWindow(EventSpan(x.events.data(), x.events.size()), und, x.scene.t_ref_us);
    return x;
  }();
  return win;
}

// With --benchmark_repetitions, the fastest repetition beside the median: on a
// shared machine the median moves with the neighbours' load, the minimum much less.
double Fastest(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }

void Label(benchmark::State& state, const Window& win) {
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * win.w.size()));
  state.counters["events"] = static_cast<double>(win.w.size());
}

void BM_TtcMemcpyReference(benchmark::State& state) {
  const Window& win = TheWindow();
  std::vector<Event> dst(win.events.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), win.events.data(), win.events.size() * sizeof(Event));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * win.events.size() * sizeof(Event)));
  Label(state, win);
}
BENCHMARK(BM_TtcMemcpyReference)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

void BM_LinearTimeSurface(benchmark::State& state) {
  const Window& win = TheWindow();
  for (auto _ : state) benchmark::DoNotOptimize(repr::BuildLinearTimeSurface(win.w, win.scene.roi).smoothed.data);
  Label(state, win);
}
BENCHMARK(BM_LinearTimeSurface)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

void BM_EttcLinearOnly(benchmark::State& state) {
  const Window& win = TheWindow();
  ttc::EttcOptions o;
  o.refine = false;
  double az = 0;
  for (auto _ : state) az = ttc::EstimateEttc(win.w, win.scene.roi, o).a.z();
  state.counters["a_z"] = az;
  Label(state, win);
}
BENCHMARK(BM_EttcLinearOnly)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

// The fast variant: normal flow from the smoothed LTS gradient instead of plane fits.
void BM_EttcLinearOnlyLtsFlow(benchmark::State& state) {
  const Window& win = TheWindow();
  ttc::EttcOptions o;
  o.refine = false;
  o.flow_source = ttc::FlowSource::kLtsGradient;
  double az = 0;
  for (auto _ : state) az = ttc::EstimateEttc(win.w, win.scene.roi, o).a.z();
  state.counters["a_z"] = az;
  Label(state, win);
}
BENCHMARK(BM_EttcLinearOnlyLtsFlow)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

void BM_EttcFull(benchmark::State& state) {
  const Window& win = TheWindow();
  double az = 0;
  for (auto _ : state) az = ttc::EstimateEttc(win.w, win.scene.roi).a.z();
  state.counters["a_z"] = az;
  Label(state, win);
}
BENCHMARK(BM_EttcFull)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

void BM_CmaxEvaluation(benchmark::State& state) {
  const Window& win = TheWindow();
  motion::ContrastFunction fn(win.w, {motion::WarpKind::kTimeVariantAffine}, win.scene.roi);
  const double a[3] = {0.02, -0.01, 0.9};
  double g[3];
  for (auto _ : state) benchmark::DoNotOptimize(fn.Evaluate(a, g));
  state.counters["roi_px"] = win.scene.roi.width() * win.scene.roi.height();
  Label(state, win);
}
BENCHMARK(BM_CmaxEvaluation)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

void BM_EttcCmaxRefinement(benchmark::State& state) {
  const Window& win = TheWindow();
  const ttc::EttcEstimate init = ttc::EstimateEttc(win.w, win.scene.roi);
  double az = 0, evals = 0;
  for (auto _ : state) {
    motion::ContrastFunction fn(win.w, {motion::WarpKind::kTimeVariantAffine}, win.scene.roi);
    const motion::CmaxResult r = motion::MaximizeContrast(fn, init.a.data());
    az = r.theta[2];
    evals = static_cast<double>(r.evaluations);
  }
  state.counters["a_z"] = az;
  state.counters["evaluations"] = evals;
  Label(state, win);
}
BENCHMARK(BM_EttcCmaxRefinement)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

}  // namespace
}  // namespace saccade
