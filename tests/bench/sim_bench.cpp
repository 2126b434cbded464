// Simulation benchmarks: one full-resolution render of the forward-collision
// scene, and one event-simulator step over it (render + events).
#include <benchmark/benchmark.h>

#include "engine/io/decode_sink.h"
#include "engine/sim/scenario.h"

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
