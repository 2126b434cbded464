// The HOG-SVM detector on one core (OpenCV limited to one thread): labelling
// region proposals on a 1280x720 RGB frame (paper 001's EPCNet, one HOG per
// component at the proposal box) against searching the 640-px frame (its full
// frame), beside a memcpy of the frame's bytes. The model has the five
// components train-detector gives car-park (car 64x48 and 64x24, cyclist 24x64
// and 48x64, person 24x64); its weights do not change the cost, and its bias
// keeps every window below the margin, so suppression is not timed.
#include <benchmark/benchmark.h>

#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "engine/detect/hog_svm.h"

namespace saccade {
namespace {

detect::HogSvmModel CarParkShapedModel() {
  detect::HogSvmModel m;
  cv::RNG rng(3);
  const std::pair<const char*, cv::Size> comps[] = {{"car", {64, 48}}, {"car", {64, 24}}, {"cyclist", {24, 64}},
                                                    {"cyclist", {48, 64}}, {"person", {24, 64}}};
  for (const auto& [label, w] : comps) {
    detect::HogSvmClass c;
    c.label = label;
    c.window = w;
    c.weights.resize(cv::HOGDescriptor(w, {16, 16}, {8, 8}, {8, 8}, 9).getDescriptorSize());
    for (float& v : c.weights) v = static_cast<float>(rng.uniform(-0.05, 0.05));
    c.bias = -1e3f;
    m.classes.push_back(c);
  }
  return m;
}

const cv::Mat& Frame() {
  static const cv::Mat frame = [] {
    cv::Mat f(720, 1280, CV_8UC3);
    cv::RNG rng(5);
    rng.fill(f, cv::RNG::NORMAL, cv::Scalar::all(110), cv::Scalar::all(30));
    cv::GaussianBlur(f, f, cv::Size(5, 5), 1.5);
    return f;
  }();
  return frame;
}

void BM_HogSvmFrameMemcpyReference(benchmark::State& state) {
  const cv::Mat& f = Frame();
  std::vector<uint8_t> dst(f.total() * f.elemSize());
  for (auto _ : state) {
    std::memcpy(dst.data(), f.data, dst.size());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * dst.size()));
}
BENCHMARK(BM_HogSvmFrameMemcpyReference)->Unit(benchmark::kMillisecond);

// Ten proposals of car-park's sizes (60-300 px), each scored by the five components.
void BM_HogSvmClassify10Proposals(benchmark::State& state) {
  cv::setNumThreads(1);
  auto det = detect::MakeHogSvmDetector(CarParkShapedModel());
  std::vector<cv::Rect2d> boxes;
  for (int i = 0; i < 10; ++i) boxes.emplace_back(60 + 110 * i, 200 + 20 * (i % 3), 40 + 26 * i, 60 + 15 * (i % 5));
  size_t labelled = 0;
  for (auto _ : state) {
    for (const cv::Rect2d& b : boxes) labelled += det->Classify(Frame(), b)->has_value();
  }
  state.counters["labelled"] = static_cast<double>(labelled);
  state.counters["proposals_per_s"] = benchmark::Counter(static_cast<double>(state.iterations() * boxes.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HogSvmClassify10Proposals)->Unit(benchmark::kMillisecond);

// Paper 001's full frame: the frame downscaled to 640 px and searched over a 1.1 pyramid.
void BM_HogSvmDetectFullFrame640(benchmark::State& state) {
  cv::setNumThreads(1);
  auto det = detect::MakeHogSvmDetector(CarParkShapedModel());
  cv::Mat small;
  cv::resize(Frame(), small, cv::Size(640, 360), 0, 0, cv::INTER_AREA);
  size_t found = 0;
  for (auto _ : state) found += det->Detect(small)->size();
  state.counters["found"] = static_cast<double>(found);
}
BENCHMARK(BM_HogSvmDetectFullFrame640)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace saccade
