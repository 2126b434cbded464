#include "engine/detect/image_detector.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

namespace saccade::detect {

namespace {

class HogPeople final : public ImageDetector {
 public:
  HogPeople() { hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector()); }
  std::string name() const override { return "hog-people"; }
  Result<std::vector<ImageDetection>> Detect(const cv::Mat& bgr) override {
    std::vector<ImageDetection> out;
    if (bgr.empty() || bgr.cols < hog_.winSize.width || bgr.rows < hog_.winSize.height) return out;
    std::vector<cv::Rect> found;
    std::vector<double> weights;
    try {
      hog_.detectMultiScale(bgr, found, weights, 0, cv::Size(8, 8), cv::Size(), 1.05, 2.0);
    } catch (const cv::Exception& e) {
      return Status::Failure(std::string("HOG detector: ") + e.what());
    }
    for (size_t i = 0; i < found.size(); ++i)
      out.push_back({cv::Rect2d(found[i]), "person", 1.0 / (1.0 + std::exp(-(i < weights.size() ? weights[i] : 0.0)))});
    return out;
  }

 private:
  cv::HOGDescriptor hog_;
};

class OnnxYolo final : public ImageDetector {
 public:
  OnnxYolo(cv::dnn::Net net, OnnxDetectorOptions o, std::string name) : net_(std::move(net)), o_(std::move(o)), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  Result<std::vector<ImageDetection>> Detect(const cv::Mat& bgr) override {
    if (bgr.empty()) return std::vector<ImageDetection>{};
    const double scale = std::min(static_cast<double>(o_.input_size) / bgr.cols, static_cast<double>(o_.input_size) / bgr.rows);
    const int w = std::max(1, static_cast<int>(std::lround(bgr.cols * scale)));
    const int h = std::max(1, static_cast<int>(std::lround(bgr.rows * scale)));
    cv::Mat resized, boxed(o_.input_size, o_.input_size, bgr.type(), cv::Scalar::all(114));
    cv::resize(bgr, resized, cv::Size(w, h));
    const cv::Point2d pad((o_.input_size - w) / 2, (o_.input_size - h) / 2);
    resized.copyTo(boxed(cv::Rect(static_cast<int>(pad.x), static_cast<int>(pad.y), w, h)));
    cv::Mat out;
    try {
      net_.setInput(cv::dnn::blobFromImage(boxed, o_.input_scale, cv::Size(), cv::Scalar(), o_.swap_rb, false, CV_32F));
      out = net_.forward();
    } catch (const cv::Exception& e) {
      return Status::Failure(name_ + ": " + e.what());
    }
    if (out.dims != 3 || out.size[2] < 6) return Status::BadInput(name_ + ": the output is not [1, N, 5 + classes]");
    return DecodeYoloRows(cv::Mat(out.size[1], out.size[2], CV_32F, out.ptr<float>()), scale, pad, o_);
  }

 private:
  cv::dnn::Net net_;
  OnnxDetectorOptions o_;
  std::string name_;
};

}  // namespace

std::unique_ptr<ImageDetector> MakeHogPeopleDetector() { return std::make_unique<HogPeople>(); }

std::vector<ImageDetection> DecodeYoloRows(const cv::Mat& rows, double scale, cv::Point2d pad, const OnnxDetectorOptions& o) {
  std::map<int, std::vector<cv::Rect2d>> boxes;
  std::map<int, std::vector<float>> scores;
  for (int r = 0; r < rows.rows; ++r) {
    const float* v = rows.ptr<float>(r);
    int best = 0;
    for (int c = 1; c < rows.cols - 5; ++c)
      if (v[5 + c] > v[5 + best]) best = c;
    const float score = v[4] * v[5 + best];
    if (!(score >= o.score_threshold)) continue;
    const double x = (v[0] - v[2] / 2 - pad.x) / scale, y = (v[1] - v[3] / 2 - pad.y) / scale;
    boxes[best].emplace_back(x, y, v[2] / scale, v[3] / scale);
    scores[best].push_back(score);
  }
  std::vector<ImageDetection> out;
  for (auto& [cls, b] : boxes) {
    std::vector<cv::Rect2d> rects = b;
    std::vector<int> keep;
    cv::dnn::NMSBoxes(rects, scores[cls], o.score_threshold, o.nms_threshold, keep);
    const std::string label = cls < static_cast<int>(o.labels.size()) && !o.labels[static_cast<size_t>(cls)].empty()
                                  ? o.labels[static_cast<size_t>(cls)]
                                  : std::to_string(cls);
    for (int k : keep) out.push_back({rects[static_cast<size_t>(k)], label, scores[cls][static_cast<size_t>(k)]});
  }
  std::stable_sort(out.begin(), out.end(), [](const ImageDetection& a, const ImageDetection& b) { return a.score > b.score; });
  return out;
}

Result<std::unique_ptr<ImageDetector>> MakeOnnxDetector(const std::string& path, const OnnxDetectorOptions& o) {
  if (!std::ifstream(path)) return Status::NotFound(path + ": cannot open the ONNX model");
  if (o.input_size < 1 || o.input_size > 4096) return Status::InvalidArgument("the ONNX input size must be 1..4096");
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception& e) {
    return Status::BadInput(path + ": not an ONNX model OpenCV can read: " + e.what());
  }
  if (net.empty()) return Status::BadInput(path + ": the ONNX model has no layers");
  auto det = std::make_unique<OnnxYolo>(std::move(net), o, "onnx:" + path.substr(path.find_last_of('/') + 1));
  // One pass on a blank frame: a model whose input or output does not fit fails here, not mid-run.
  auto probe = det->Detect(cv::Mat(o.input_size, o.input_size, CV_8UC3, cv::Scalar::all(0)));
  if (!probe.ok()) return probe.status();
  return std::unique_ptr<ImageDetector>(std::move(det));
}

Result<std::vector<ImageDetection>> DetectInCrops(ImageDetector& detector, const cv::Mat& frame, const std::vector<cv::Rect2d>& crops) {
  std::vector<ImageDetection> out;
  const cv::Rect full(0, 0, frame.cols, frame.rows);
  for (const cv::Rect2d& c : crops) {
    const cv::Rect r = cv::Rect(cv::Point(static_cast<int>(std::floor(c.x)), static_cast<int>(std::floor(c.y))),
                                cv::Point(static_cast<int>(std::ceil(c.x + c.width)), static_cast<int>(std::ceil(c.y + c.height)))) & full;
    if (r.empty()) continue;
    auto found = detector.Detect(frame(r));
    if (!found.ok()) return found.status();
    for (ImageDetection d : *found) {
      d.box.x += r.x, d.box.y += r.y;
      out.push_back(d);
    }
  }
  return out;
}

Result<std::vector<ImageDetection>> DetectDownscaled(ImageDetector& detector, const cv::Mat& frame, int max_side) {
  if (frame.empty()) return std::vector<ImageDetection>{};
  const double s = std::min(1.0, static_cast<double>(max_side) / std::max(frame.cols, frame.rows));
  cv::Mat small = frame;
  if (s < 1.0) cv::resize(frame, small, cv::Size(), s, s, cv::INTER_AREA);
  auto found = detector.Detect(small);
  if (!found.ok()) return found.status();
  for (ImageDetection& d : *found) d.box = cv::Rect2d(d.box.x / s, d.box.y / s, d.box.width / s, d.box.height / s);
  return found;
}

}  // namespace saccade::detect
