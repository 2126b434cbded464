// Simulation benchmarks: one full-resolution render of the forward-collision
// scene, one event-simulator step over it (render + events), and the RGB frame's
// 8-bit encoding with noise, next to its standard-library definition and a memcpy.
#include <benchmark/benchmark.h>

#include "engine/io/decode_sink.h"
#include "engine/sim/scenario.h"
#include "engine/sim/sensor_noise.h"

#include <cstring>
#include <vector>

namespace saccade::sim {
namespace {

const ScenarioSpec& ForwardCollision() {
  static const ScenarioSpec spec = [] {
    ScenarioParams p;
    auto s = FindScenario("forward-collision")->build(p);
    return std::move(s).value();
  }();
  return spec;
}

void BM_RenderForwardCollision1280x720(benchmark::State& state) {
  const ScenarioSpec& s = ForwardCollision();
  Renderer r(s.rig.event_camera);
  cv::Mat lum;
  double t = 5.0;
  for (auto _ : state) {
    RenderTargets out;
    out.luminance = &lum;
    r.render(s.scene, t, s.event_camera_motion(t).world_from_body, out);
    t += 0.001;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * s.rig.event_camera.width() * s.rig.event_camera.height());
  state.SetLabel("pixels/s");
}
BENCHMARK(BM_RenderForwardCollision1280x720)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderForwardCollisionRgb1920x1200(benchmark::State& state) {
  const ScenarioSpec& s = ForwardCollision();
  Renderer r(s.rig.rgb_camera);
  cv::Mat rgb;
  for (auto _ : state) {
    RenderTargets out;
    out.rgb = &rgb;
    r.render(s.scene, 5.0, s.event_camera_motion(5.0).world_from_body, out);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * s.rig.rgb_camera.width() * s.rig.rgb_camera.height());
}
BENCHMARK(BM_RenderForwardCollisionRgb1920x1200)->Unit(benchmark::kMillisecond)->UseRealTime();

// The linear RGB frame of the forward-collision camera at t = 5 s.
const cv::Mat& LinearRgbFrame() {
  static const cv::Mat rgb = [] {
    const ScenarioSpec& s = ForwardCollision();
    Renderer r(s.rig.rgb_camera);
    cv::Mat out;
    RenderTargets targets;
    targets.rgb = &out;
    r.render(s.scene, 5.0, s.event_camera_motion(5.0).world_from_body, targets);
    return out;
  }();
  return rgb;
}

void BM_EncodeRgbFrame1920x1200(benchmark::State& state) {
  const cv::Mat& rgb = LinearRgbFrame();
  unsigned frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(EncodeRgbFrame(rgb, 2.0f, 1u, frame++).data);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * rgb.total() * rgb.elemSize()));
}
BENCHMARK(BM_EncodeRgbFrame1920x1200)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodeRgbFrameWithStd1920x1200(benchmark::State& state) {
  const cv::Mat& rgb = LinearRgbFrame();
  unsigned frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(detail::EncodeRgbFrameWithStd(rgb, 2.0f, 1u, frame++).data);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * rgb.total() * rgb.elemSize()));
}
BENCHMARK(BM_EncodeRgbFrameWithStd1920x1200)->Unit(benchmark::kMillisecond)->UseRealTime();

// The physical reference: a copy of the linear frame's bytes.
void BM_EncodeRgbFrameMemcpy(benchmark::State& state) {
  const cv::Mat& rgb = LinearRgbFrame();
  const size_t bytes = rgb.total() * rgb.elemSize();
  std::vector<unsigned char> dst(bytes);
  for (auto _ : state) {
    std::memcpy(dst.data(), rgb.data, bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_EncodeRgbFrameMemcpy)->Unit(benchmark::kMillisecond)->UseRealTime();

class Discard final : public io::DecodeSink {
 public:
  Status on_events(const Event*, size_t n) override {
    count += n;
    return Status::Ok();
  }
  uint64_t count = 0;
};

// 50 ms of the sequence near the stop, where the image changes fastest.
void BM_SimulateForwardCollision50ms(benchmark::State& state) {
  const ScenarioSpec& s = ForwardCollision();
  Renderer r(s.rig.event_camera);
  const LuminanceFn render = [&](double t, cv::Mat* lum) {
    RenderTargets out;
    out.luminance = lum;
    r.render(s.scene, t, s.event_camera_motion(t).world_from_body, out);
  };
  uint64_t events = 0, renders = 0;
  for (auto _ : state) {
    EventSimulator sim(s.events, s.rig.event_camera.width(), s.rig.event_camera.height(), 1);
    Discard sink;
    if (!sim.run(render, 8.0, 8.05, &sink, Progress()).ok()) state.SkipWithError("simulation failed");
    events += sink.count;
    renders += sim.renders();
  }
  state.counters["events"] = static_cast<double>(events) / state.iterations();
  state.counters["renders"] = static_cast<double>(renders) / state.iterations();
}
BENCHMARK(BM_SimulateForwardCollision50ms)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace
}  // namespace saccade::sim
