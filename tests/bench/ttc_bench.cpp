// TTC and CMax benchmarks on one core with 2e5 events in the box (a synthetic
// looming window with exactly known motion), beside a memcpy of the same events.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "engine/session/open_input.h"
#include "engine/io/open.h"
#include "engine/motion/cmax.h"
#include "engine/core/rig.h"
#include "engine/sim/scenario.h"
#include "engine/ttc/ttc_runner.h"
#include "tests/bench/bench_files.h"
#include "engine/motion/normal_flow.h"
#include "engine/repr/bilateral.h"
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

// A divergence benchmark's batch: 0.5 s of the ventral-landing scenario (1280x720,
// divergence 0.055 /s held constant) over the whole sensor, about 75 k events, as
// saccade-cli ttc --batches-us 500000 estimates it: gathering the batch's events
// from the recording and the estimate (TtcRunner::Single), beside a memcpy of them.
struct Batch {
  std::unique_ptr<io::Recording> rec;
  std::optional<ttc::TtcInputs> inputs;
  int64_t t0_us = 500000, t1_us = 1000000;
  size_t events = 0;
};

const Batch& TheBatch() {
  static const Batch batch = [] {
    cv::setNumThreads(1);
    Batch b;
    const std::string dir = bench::TempDir() + "/ventral";
    sim::ScenarioParams p;
    p.seed = 1;
    p.duration_s = 1.0;
    p.options = {{"divergence_start", "0.065"}, {"divergence_end", "0.065"}};
    if (!sim::GenerateOnce(*sim::FindScenario("ventral-landing"), p, dir, Progress()).ok()) std::abort();
    io::OpenOptions o;
    o.use_cache = false;
    auto rec = OpenEventInput(dir + "/session.saccade", o);
    auto rig = ReadRigJson(dir + "/rig.json");
    if (!rec.ok() || !rig.ok()) std::abort();
    b.rec = std::move(rec).value();
    ttc::TtcInputs in;
    in.events = b.rec->events.span();
    in.undistorter = motion::Undistorter(rig->event_camera);
    in.track = ttc::BoxTrack::Fixed({0, 0, 1280, 720});
    b.inputs = std::move(in);
    b.events = b.rec->events.span().slice(b.t0_us, b.t1_us).size();
    return b;
  }();
  return batch;
}

void BatchLabel(benchmark::State& state, const Batch& b) {
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * b.events));
  state.counters["events"] = static_cast<double>(b.events);
}

void BM_BatchMemcpyReference(benchmark::State& state) {
  const Batch& b = TheBatch();
  const EventSpan span = b.rec->events.span().slice(b.t0_us, b.t1_us);
  std::vector<Event> dst(span.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), span.data(), span.size() * sizeof(Event));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * span.size() * sizeof(Event)));
  BatchLabel(state, b);
}
BENCHMARK(BM_BatchMemcpyReference)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

void BatchEstimate(benchmark::State& state, ttc::TtcMethod method) {
  const Batch& b = TheBatch();
  ttc::TtcRunOptions o;
  o.method = method;
  ttc::TtcRunner runner(*b.inputs, o);
  double az = 0;
  for (auto _ : state) {
    auto e = runner.Single(b.t0_us, b.t1_us);
    az = e.ok() && e->valid ? e->a.z() : std::nan("");
  }
  state.counters["a_z"] = az;  // the truth: 0.055
  BatchLabel(state, b);
}
void BM_BatchEttc(benchmark::State& state) { BatchEstimate(state, ttc::TtcMethod::kEttc); }
BENCHMARK(BM_BatchEttc)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);
void BM_BatchEttcCmax(benchmark::State& state) { BatchEstimate(state, ttc::TtcMethod::kEttcCmax); }
BENCHMARK(BM_BatchEttcCmax)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", Fastest);

// Stages of one linear-only estimate, each alone on the benchmark window.
cv::Mat RawLts(const Window& win) {
  repr::LtsOptions o;
  o.smooth = false;
  return repr::BuildLinearTimeSurface(win.w, win.scene.roi, o).raw;
}

// The raw LTS by a scatter of the events (the --flow lts path).
void BM_StageLtsScatter(benchmark::State& state) {
  const Window& win = TheWindow();
  repr::LtsOptions o;
  o.smooth = false;
  for (auto _ : state) benchmark::DoNotOptimize(repr::BuildLinearTimeSurface(win.w, win.scene.roi, o).raw.data);
}
BENCHMARK(BM_StageLtsScatter)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", Fastest);

// The events bucketed by pixel for the plane fits, alone...
void BM_StageIndex(benchmark::State& state) {
  const Window& win = TheWindow();
  for (auto _ : state) {
    motion::PixelEventIndex idx(win.w, win.scene.roi);
    benchmark::DoNotOptimize(idx.times());
  }
}
BENCHMARK(BM_StageIndex)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", Fastest);

// ...and with the raw LTS gathered in the same pass (the plane-fit path).
void BM_StageLtsAndIndex(benchmark::State& state) {
  const Window& win = TheWindow();
  repr::LtsOptions o;
  o.smooth = false;
  for (auto _ : state) {
    std::optional<motion::PixelEventIndex> idx;
    benchmark::DoNotOptimize(repr::BuildLinearTimeSurface(win.w, win.scene.roi, o, &idx).raw.data);
    benchmark::DoNotOptimize(idx->times());
  }
}
BENCHMARK(BM_StageLtsAndIndex)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", Fastest);

// The smoothing chain: median 3x3, bilateral, Gaussian.
void BM_StageSmoothing(benchmark::State& state) {
  repr::LinearTimeSurface lts;
  lts.raw = RawLts(TheWindow());
  const repr::LtsOptions o;
  for (auto _ : state) {
    repr::SmoothLinearTimeSurface(&lts, o);
    benchmark::DoNotOptimize(lts.smoothed.data);
  }
}
BENCHMARK(BM_StageSmoothing)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", Fastest);

// The bilateral filter alone, Saccade's and OpenCV's (max_diff: their largest difference, s).
void BM_StageBilateral(benchmark::State& state) {
  const cv::Mat raw = RawLts(TheWindow());
  const repr::LtsOptions o;
  cv::Mat m, ref;
  cv::bilateralFilter(raw, ref, o.bilateral_diameter, o.bilateral_sigma_time_s, o.bilateral_sigma_space_px);
  for (auto _ : state) {
    repr::BilateralFilter(raw, m, o.bilateral_diameter, o.bilateral_sigma_time_s, o.bilateral_sigma_space_px);
    benchmark::DoNotOptimize(m.data);
  }
  state.counters["max_diff"] = cv::norm(m, ref, cv::NORM_INF);
}
BENCHMARK(BM_StageBilateral)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", Fastest);

void BM_StageBilateralOpenCv(benchmark::State& state) {
  const cv::Mat raw = RawLts(TheWindow());
  const repr::LtsOptions o;
  cv::Mat m;
  for (auto _ : state) {
    cv::bilateralFilter(raw, m, o.bilateral_diameter, o.bilateral_sigma_time_s, o.bilateral_sigma_space_px);
    benchmark::DoNotOptimize(m.data);
  }
}
BENCHMARK(BM_StageBilateralOpenCv)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", Fastest);

// The gradients and second derivatives of the contour band.
void BM_StageSobel(benchmark::State& state) {
  const Window& win = TheWindow();
  const cv::Mat S = repr::BuildLinearTimeSurface(win.w, win.scene.roi).surface();
  cv::Mat gx, gy, gxx, gyy, gxy;
  for (auto _ : state) {
    cv::Sobel(S, gx, CV_32F, 1, 0, 3, 1.0 / 8);
    cv::Sobel(S, gy, CV_32F, 0, 1, 3, 1.0 / 8);
    cv::Sobel(gx, gxx, CV_32F, 1, 0, 3, 1.0 / 8);
    cv::Sobel(gy, gyy, CV_32F, 0, 1, 3, 1.0 / 8);
    cv::Sobel(gx, gxy, CV_32F, 0, 1, 3, 1.0 / 8);
    benchmark::DoNotOptimize(gxy.data);
  }
}
BENCHMARK(BM_StageSobel)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", Fastest);

// The plane fits at the estimate's own contour points.
void BM_StageFits(benchmark::State& state) {
  const Window& win = TheWindow();
  ttc::EttcOptions o;
  o.refine = false;
  const ttc::EttcEstimate e = ttc::EstimateEttc(win.w, win.scene.roi, o);
  std::optional<motion::PixelEventIndex> idx;
  const repr::LinearTimeSurface lts = repr::BuildLinearTimeSurface(win.w, win.scene.roi, o.lts, &idx);
  const cv::Mat& S = lts.surface();
  cv::Mat gx, gy;
  cv::Sobel(S, gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(S, gy, CV_32F, 0, 1, 3, 1.0 / 8);
  const motion::PixelFrame& fr = win.w.frame;
  struct Point {
    int u, v;
    double t, hint;
  };
  std::vector<Point> points;
  for (const auto& c : e.contour) {
    const int u = static_cast<int>(std::lround(c.x * fr.fx + fr.cx)) - win.scene.roi.x0;
    const int v = static_cast<int>(std::lround(c.y * fr.fy + fr.cy)) - win.scene.roi.y0;
    points.push_back({u, v, S.at<float>(v, u), std::hypot(gx.at<float>(v, u), gy.at<float>(v, u))});
  }
  int ok = 0;
  for (auto _ : state) {
    ok = 0;
    for (const Point& p : points) ok += motion::FitNormalFlow(*idx, p.u, p.v, p.t, p.hint, o.flow).has_value();
  }
  state.counters["fits"] = static_cast<double>(points.size());
  state.counters["ok"] = ok;
}
BENCHMARK(BM_StageFits)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", Fastest);

}  // namespace
}  // namespace saccade
