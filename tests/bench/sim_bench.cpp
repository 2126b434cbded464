// Simulation benchmarks: one full-resolution render of the forward-collision
// scene, one event-simulator step over it (render + events), and the RGB frame's
// 8-bit encoding with noise, next to its standard-library definition and a memcpy.
#include <benchmark/benchmark.h>

#include "engine/io/decode_sink.h"
#include "engine/io/png_writer.h"
#include "engine/sim/scenario.h"
#include "engine/sim/sensor_noise.h"

#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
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

void BM_EncodeRgbFrameExact1920x1200(benchmark::State& state) {
  const cv::Mat& rgb = LinearRgbFrame();
  unsigned frame = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(detail::EncodeRgbFrameExact(rgb, 2.0f, 1u, frame++).data);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * rgb.total() * rgb.elemSize()));
}
BENCHMARK(BM_EncodeRgbFrameExact1920x1200)->Unit(benchmark::kMillisecond)->UseRealTime();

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

// The PNG writing of an RGB frame, on the 8-bit frame EncodeRgbFrame makes: as
// Generate writes them (io::WritePng, to a file past the page cache, Huffman codes
// only; argument 0: with ISA-L's matching instead), and as OpenCV's imencode would
// with its fastest setting for such frames (zlib's Huffman only).
void BM_WritePngRgbFrame1920x1200(benchmark::State& state) {
  const cv::Mat frame = EncodeRgbFrame(LinearRgbFrame(), 2.0f, 1u, 0);
  const std::string path = (std::filesystem::temp_directory_path() / "saccade-bench-frame.png").string();
  io::PngOptions o;
  o.past_page_cache = true;
  o.literals_only = state.range(0) != 0;
  for (auto _ : state)
    if (!io::WritePng(path, frame, o).ok()) state.SkipWithError("writing the PNG failed");
  state.counters["png_MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * frame.total() * frame.elemSize()));
}
BENCHMARK(BM_WritePngRgbFrame1920x1200)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_EncodePngRgbFrame1920x1200(benchmark::State& state) {
  const cv::Mat frame = EncodeRgbFrame(LinearRgbFrame(), 2.0f, 1u, 0);
  std::vector<unsigned char> png;
  for (auto _ : state) {
    cv::imencode(".png", frame, png, {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY});
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["png_MB"] = static_cast<double>(png.size()) / 1e6;
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * frame.total() * frame.elemSize()));
}
BENCHMARK(BM_EncodePngRgbFrame1920x1200)->Unit(benchmark::kMillisecond)->UseRealTime();

// Generates forward-collision with `p` into a scratch folder, from nothing, each iteration.
void GenerateForwardCollision(benchmark::State& state, const ScenarioParams& p, const char* folder) {
  const Scenario* sc = FindScenario("forward-collision");
  const std::string dir = (std::filesystem::temp_directory_path() / folder).string();
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    if (!sc || !Generate(*sc, p, dir, Progress()).ok()) state.SkipWithError("generation failed");
  }
  std::filesystem::remove_all(dir);
}

// The workstation's built-in demo from nothing to its folder (forward-collision,
// 3 s at scale 0.35, seed 1: what the GUI's first start waits for), every core.
void BM_GenerateBuiltInDemo(benchmark::State& state) {
  ScenarioParams p;
  p.seed = 1;
  p.duration_s = 3.0;
  p.options["scale"] = "0.35";
  GenerateForwardCollision(state, p, "saccade-bench-demo");
}
BENCHMARK(BM_GenerateBuiltInDemo)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// The whole forward-collision sequence at full resolution (10 s, seed 1, defaults:
// `saccade-cli demo forward-collision`), every core; about a minute and a half.
void BM_GenerateForwardCollision10s(benchmark::State& state) {
  ScenarioParams p;
  p.seed = 1;
  GenerateForwardCollision(state, p, "saccade-bench-fc");
}
BENCHMARK(BM_GenerateForwardCollision10s)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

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
  cv::Mat ids;
  const TiledLuminanceFn render = [&](double t, const TileMask& due, cv::Mat* lum, cv::Mat* outline) {
    RenderTargets out;
    out.luminance = lum;
    out.object_id = &ids;
    out.silhouette = outline;
    out.tiles = due.all() ? nullptr : &due;
    r.render(s.scene, t, s.event_camera_motion(t).world_from_body, out);
  };
  uint64_t events = 0, renders = 0;
  for (auto _ : state) {
    EventSimulator sim(s.events, s.rig.event_camera.width(), s.rig.event_camera.height(), 1);
    Discard sink;
    if (!sim.run_tiles(render, 8.0, 8.05, &sink, Progress()).ok()) state.SkipWithError("simulation failed");
    events += sink.count;
    renders += sim.renders();
  }
  state.counters["events"] = static_cast<double>(events) / state.iterations();
  state.counters["renders"] = static_cast<double>(renders) / state.iterations();
}
BENCHMARK(BM_SimulateForwardCollision50ms)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace
}  // namespace saccade::sim
