// COCO bounding-box evaluation, computed the way pycocotools' COCOeval computes
// it (cocodataset/cocoapi PythonAPI/pycocotools/cocoeval.py), quirks included:
// GT ids must be >= 1 to ever match, IoU == threshold matches, ties go to the
// later GT, area ranges are inclusive at both ends, detections use w*h while GT
// uses its stored area, scores are ordered by a stable sort, and the summary's
// AP50 / AP75 rows are found by float equality among the IoU thresholds.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::eval {

struct CocoBox {
  double x = 0, y = 0, w = 0, h = 0;  // top-left corner and size, pixels
};

struct CocoGt {
  int64_t id = 0;  // must be >= 1 (pycocotools treats a match to id 0 as "unmatched")
  int64_t image_id = 0;
  int64_t category_id = 0;
  CocoBox bbox;
  double area = 0;  // from the file, not recomputed from the box
  bool iscrowd = false;
};

struct CocoDt {
  int64_t image_id = 0;
  int64_t category_id = 0;
  CocoBox bbox;
  double score = 0;
};

struct CocoData {
  std::vector<int64_t> image_ids;     // the GT's images; detections elsewhere are an error
  std::vector<int64_t> category_ids;  // the GT's categories; detections of others are dropped
  std::vector<std::string> category_names;  // parallel to category_ids (may be empty strings)
  std::vector<CocoGt> gt;
  std::vector<CocoDt> dt;
};

// numpy.linspace(start, stop, num) value for value: start + i * step, the last = stop.
std::vector<double> NumpyLinspace(double start, double stop, int num);

struct CocoParams {
  std::vector<double> iou_thrs = NumpyLinspace(0.5, 0.95, 10);
  std::vector<double> rec_thrs = NumpyLinspace(0.0, 1.0, 101);
  std::vector<int> max_dets = {1, 10, 100};  // at least three; the last bounds every image
  std::vector<std::array<double, 2>> area_rngs = {{0, 1e10}, {0, 32 * 32}, {32 * 32, 96 * 96}, {96 * 96, 1e10}};
  std::vector<std::string> area_labels = {"all", "small", "medium", "large"};
  bool use_cats = true;
};

struct CocoEvaluation {
  CocoParams params;
  std::vector<int64_t> category_ids;  // evaluated (sorted), or {-1} without use_cats
  // precision[t][r][k][a][m] and recall[t][k][a][m], flattened in that order; -1 = no GT.
  std::vector<double> precision, recall;
  size_t T = 0, R = 0, K = 0, A = 0, M = 0;
  // AP AP50 AP75 APs APm APl AR1 AR10 AR100 ARs ARm ARl, as summarize() computes them.
  std::array<double, 12> stats{};
  // The 12 lines summarize() prints, in its exact text format.
  std::vector<std::string> summary_lines;

  double Precision(size_t t, size_t r, size_t k, size_t a, size_t m) const {
    return precision[(((t * R + r) * K + k) * A + a) * M + m];
  }
  double Recall(size_t t, size_t k, size_t a, size_t m) const { return recall[((t * K + k) * A + a) * M + m]; }
  // Mean of the defined precisions at IoU index t (area "all", the last maxDets), -1 if none.
  double ApAtIou(size_t t) const;
  // Mean over IoU thresholds of category k's precisions (area "all", the last maxDets), -1 if none.
  double ApOfCategory(size_t k) const;
  double ApOfCategoryAtIou(size_t k, size_t t) const;
};

// Refuses parameters pycocotools cannot summarise (fewer than three max_dets,
// no thresholds, area labels not parallel to ranges) and detections on images
// the GT does not list (pycocotools asserts on those).
Result<CocoEvaluation> EvaluateCoco(const CocoData& data, const CocoParams& params = {});

// numpy's pairwise summation (np.add.reduce on a contiguous float64 array),
// so that means agree with pycocotools to the last bit.
double NumpySum(const double* a, size_t n);

// The IoU of a detection box with a GT box (pycocotools' bbIou: no +1; the
// union is the detection's area alone when the GT is a crowd).
double BoxIou(const CocoBox& dt, const CocoBox& gt, bool gt_crowd);

}  // namespace saccade::eval
