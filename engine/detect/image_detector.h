// Detectors that run on RGB images, for paper 001's comparison of full frames,
// crops and event region proposals: OpenCV's built-in HOG people detector
// (no download needed), and any ONNX model with a YOLO-style output loaded
// through OpenCV DNN when the user supplies one.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::detect {

struct ImageDetection {
  cv::Rect2d box;  // image pixels
  std::string label;
  double score = 0;
};

class ImageDetector {
 public:
  virtual ~ImageDetector() = default;
  virtual std::string name() const = 0;
  virtual Result<std::vector<ImageDetection>> Detect(const cv::Mat& bgr) = 0;
  // A detector that is also a classifier labels one box of the image (frame
  // pixels) by itself; none when no class fits. Others are asked to detect in a crop.
  virtual bool can_classify() const { return false; }
  virtual Result<std::optional<ImageDetection>> Classify(const cv::Mat& /*bgr*/, const cv::Rect2d& box) {
    return Status::Unsupported(name() + " cannot classify a box (" + std::to_string(box.width) + " px wide)");
  }
};

// cv::HOGDescriptor with its default people detector (64x128 windows), label
// "person"; the SVM margin squashed to (0, 1) is the score.
std::unique_ptr<ImageDetector> MakeHogPeopleDetector();

struct OnnxDetectorOptions {
  int input_size = 640;            // square input, letterboxed
  double input_scale = 1.0 / 255;  // pixel values times this
  bool swap_rb = true;             // BGR frames to the RGB the model expects
  float score_threshold = 0.25f;   // objectness x class score
  float nms_threshold = 0.45f;
  std::vector<std::string> labels;  // class names by index ("" -> the index)
};

// A model whose output is N rows of (cx, cy, w, h, objectness, class scores...)
// in input pixels (YOLOv5's layout, [1, N, 5 + C]). The file is read and the
// network checked with one forward pass on a blank input.
Result<std::unique_ptr<ImageDetector>> MakeOnnxDetector(const std::string& path, const OnnxDetectorOptions& options = {});

// Decoding of such an output for an image letterboxed by `scale` and `pad`
// (input = image * scale + pad), with per-class non-maximum suppression.
std::vector<ImageDetection> DecodeYoloRows(const cv::Mat& rows, double scale, cv::Point2d pad, const OnnxDetectorOptions& o);

// Paper 001's crop: the detector on each crop of the frame (clipped to it),
// detections mapped back to frame pixels.
Result<std::vector<ImageDetection>> DetectInCrops(ImageDetector& detector, const cv::Mat& frame,
                                                 const std::vector<cv::Rect2d>& crops);
// The frame downscaled so that its longer side is max_side (the CNN's input
// limit), detected, and the boxes scaled back.
Result<std::vector<ImageDetection>> DetectDownscaled(ImageDetector& detector, const cv::Mat& frame, int max_side);

}  // namespace saccade::detect
