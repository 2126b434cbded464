// Event + RGB calibration of a calibration-rig sequence on one core: the blink
// masks alone, one RGB frame's corner detection, and the whole extraction and
// calibration, beside a memcpy of the recording's events. The sequence is too
// large to generate per run (20 poses: 201 M events, about 45 min to simulate):
// SACCADE_CALIB_RIG names its folder (saccade-cli demo calibration-rig -o DIR).
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <opencv2/core.hpp>

#include "calibration/blink.h"
#include "calibration/event_rgb.h"
#include "engine/session/sequence.h"

namespace saccade::calib {
namespace {

struct RigData {
  std::unique_ptr<Sequence> seq;
  CheckerboardOptions board;
  BlinkOptions blink;
  std::string error;
};

const RigData& TheRig() {
  static const RigData r = [] {
    cv::setNumThreads(1);
    RigData x;
    const char* dir = std::getenv("SACCADE_CALIB_RIG");
    if (!dir) {
      x.error = "set SACCADE_CALIB_RIG to a folder written by saccade-cli demo calibration-rig -o DIR";
      return x;
    }
    auto s = LoadSequence(std::string(dir) + "/session.saccade", io::OpenOptions());
    if (!s.ok()) {
      x.error = s.status().message();
      return x;
    }
    x.seq = std::move(s).value();
    const auto& b = x.seq->session->board;
    if (!b.is_object() || !x.seq->frames) {
      x.error = "the session has no board or no frames";
      return x;
    }
    x.board.inner_cols = b.value("inner_cols", 9);
    x.board.inner_rows = b.value("inner_rows", 6);
    x.board.square_m = b.value("square_m", 0.04);
    x.blink.period_us = b.value("blink_period_us", int64_t{10000});
    return x;
  }();
  return r;
}

size_t EventBytes(const RigData& r) { return r.seq->events->events.size() * sizeof(Event); }

void BM_CalibrationRigEventsMemcpy(benchmark::State& state) {
  const RigData& r = TheRig();
  if (!r.error.empty()) return state.SkipWithError(r.error.c_str());
  const size_t n = EventBytes(r);
  std::vector<char> dst(n);
  for (auto _ : state) {
    std::memcpy(dst.data(), r.seq->events->events.data(), n);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * n));
}
BENCHMARK(BM_CalibrationRigEventsMemcpy)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_CalibrationRigBlinkFrames(benchmark::State& state) {
  const RigData& r = TheRig();
  if (!r.error.empty()) return state.SkipWithError(r.error.c_str());
  size_t frames = 0;
  for (auto _ : state) {
    const auto f = BlinkFrames(r.seq->events->events.span(), r.seq->events->info.width, r.seq->events->info.height, r.blink);
    frames = f.size();
  }
  state.counters["periods"] = static_cast<double>(frames);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * EventBytes(r)));
}
BENCHMARK(BM_CalibrationRigBlinkFrames)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_CalibrationRigRgbCorners(benchmark::State& state) {
  const RigData& r = TheRig();
  if (!r.error.empty()) return state.SkipWithError(r.error.c_str());
  // A frame in the middle of the first still pose.
  const auto& ts = r.seq->frames->timestamps();
  auto img = r.seq->frames->read(r.seq->frames->nearest(ts.front() + 500000));
  if (!img.ok()) return state.SkipWithError(img.status().message().c_str());
  bool found = false;
  for (auto _ : state) found = DetectCorners(*img, r.board, Detector::kAuto).found;
  state.counters["found"] = found;
  state.counters["pixels"] = static_cast<double>(img->total());
}
BENCHMARK(BM_CalibrationRigRgbCorners)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_CalibrationRigExtractAndCalibrate(benchmark::State& state) {
  const RigData& r = TheRig();
  if (!r.error.empty()) return state.SkipWithError(r.error.c_str());
  std::atomic<int> reports{0};
  const Progress progress([&reports](double, const std::string&) {
    ++reports;
    return true;
  });
  size_t pairs = 0, poses = 0;
  double rotation_deg = 0;
  for (auto _ : state) {
    auto p = ExtractPosePairs(r.seq->events->events.span(), r.seq->events->info.width, r.seq->events->info.height,
                              r.seq->frames.get(), r.board, r.blink, Detector::kAuto, progress.sub(0, 0.8));
    if (!p.ok()) return state.SkipWithError(p.status().message().c_str());
    poses = p->size();
    auto c = CalibrateEventRgb(std::move(p).value(), r.board, {}, progress.sub(0.8, 1.0));
    if (!c.ok()) return state.SkipWithError(c.status().message().c_str());
    pairs = c->stereo.pairs.size();
    if (r.seq->rig) rotation_deg = CompareRigs(c->rig(), *r.seq->rig).rotation_deg;
  }
  state.counters["poses"] = static_cast<double>(poses);
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["rotation_err_deg"] = rotation_deg;
  state.counters["progress_reports"] = reports.load();
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * EventBytes(r)));
}
BENCHMARK(BM_CalibrationRigExtractAndCalibrate)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace saccade::calib
