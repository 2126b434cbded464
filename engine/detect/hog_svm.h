// A detector that needs no download: one linear SVM per class on HOG features
// (Dalal and Triggs' pedestrian detector, one window shape per class), trained
// here from RGB frames with GT boxes, e.g. a simulated session with another
// seed. It stands in for paper 001's CNN in the full frame / crop / proposal
// comparison, and as the proposals' classifier it scores only the proposal box.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/detect/image_detector.h"

namespace saccade::detect {

// One class: its window (pixels, multiples of 8, the object plus the margin)
// and the SVM decision w . hog(window) + bias.
struct HogSvmClass {
  std::string label;
  cv::Size window;
  std::vector<float> weights;
  float bias = 0;
};

struct HogSvmModel {
  std::vector<HogSvmClass> classes;
  // The window holds the object and this fraction of its size on each side
  // (Dalal and Triggs' 64x128 window around a 48x96 person: 1/8 vertically).
  double margin = 0.125;
};

// One training frame: the image and its GT boxes (frame pixels) with labels.
// A box with an empty label is neither an example nor background (a barely
// visible object): random windows avoid it and detections on it are not false positives.
struct LabelledFrame {
  cv::Mat bgr;
  std::vector<cv::Rect2d> boxes;
  std::vector<std::string> labels;
};

struct HogSvmTrainOptions {
  int window_long_side = 64;   // the longer window side; the shorter follows the class's median aspect
  double min_box_px = 12;      // GT boxes with a smaller side are not used as examples
  int negatives_per_frame = 12;  // random background windows per frame
  int jittered_copies = 2;       // extra examples per GT box, shifted and scaled by up to `jitter`
  double jitter = 0.15;
  int hard_negative_rounds = 1;  // detect on the training frames, add the false positives, train again
  int max_hard_negatives = 4000;
  double c = 0.01;               // the SVM's soft-margin constant
  // A class whose boxes' upper-quartile aspect exceeds this times the lower
  // quartile's gets two components (0: one per class).
  double split_aspect = 1.6;
  uint64_t seed = 1;
};

// How one class's final SVM separates its own training examples.
struct HogSvmClassStats {
  std::string label;
  size_t positives = 0, negatives = 0, hard_negatives = 0;
  size_t positives_right = 0, negatives_right = 0;  // decision > 0 / <= 0
};

// Trains one class-vs-rest SVM per label found in the frames (at least two
// examples each), or two for a class of widely varying shape (the model then
// holds two entries with that label). Fails with a clear message when there are no examples.
Result<HogSvmModel> TrainHogSvm(const std::vector<LabelledFrame>& frames, const HogSvmTrainOptions& options = {},
                                const Progress& progress = Progress(), std::vector<HogSvmClassStats>* stats = nullptr);

// JSON: {"format": "saccade-hog-svm", "version": 1, "margin": m, "classes":
// [{"label", "window": [w, h], "bias", "weights": [...]}]}; errors name the class and field.
Status SaveHogSvm(const std::string& path, const HogSvmModel& model);
Result<HogSvmModel> LoadHogSvm(const std::string& path);

struct HogSvmDetectOptions {
  double hit_margin = 0.0;    // SVM decision needed for a detection
  double scale_step = 1.1;    // image pyramid factor
  double nms_iou = 0.4;       // suppression within and across classes
  // Objects smaller than the window without its margin are not found (no upscaling).
};

// Sliding windows over a pyramid for Detect; the best class at the box itself for Classify.
std::unique_ptr<ImageDetector> MakeHogSvmDetector(HogSvmModel model, const HogSvmDetectOptions& options = {});

}  // namespace saccade::detect
