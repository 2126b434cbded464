#include "engine/eval/detection_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace saccade::eval {

double RelativeContrast(const cv::Mat& image, const cv::Rect2d& gt_box) {
  const cv::Rect frame(0, 0, image.cols, image.rows);
  const cv::Rect m = cv::Rect(cv::Point(static_cast<int>(std::floor(gt_box.x)), static_cast<int>(std::floor(gt_box.y))),
                              cv::Point(static_cast<int>(std::ceil(gt_box.x + gt_box.width)),
                                        static_cast<int>(std::ceil(gt_box.y + gt_box.height)))) & frame;
  if (m.empty()) return std::numeric_limits<double>::quiet_NaN();
  cv::Mat f;
  image.convertTo(f, CV_32F);
  double max_m = 0;
  cv::minMaxLoc(f(m), nullptr, &max_m);
  if (!(max_m > 0)) return std::numeric_limits<double>::quiet_NaN();
  cv::Mat mask(f.size(), CV_8U, cv::Scalar(255));
  mask(m).setTo(0);
  double max_b = 0;
  if (cv::countNonZero(mask) > 0) cv::minMaxLoc(f, nullptr, &max_b, nullptr, nullptr, mask);
  return (max_m - max_b) / max_m;
}

double BoxIoU(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double i = (a & b).area();
  const double u = a.area() + b.area() - i;
  return u > 0 ? i / u : 0.0;
}

bool DetectsObstacle(const cv::Rect2d& d, const cv::Rect2d& gt) {
  const cv::Point2d c(d.x + d.width / 2, d.y + d.height / 2);
  const bool inside = c.x >= gt.x && c.x <= gt.x + gt.width && c.y >= gt.y && c.y <= gt.y + gt.height;
  return inside || BoxIoU(d, gt) >= 0.5;
}

std::vector<const io::Box*> EventCameraBoxesByTime(const std::vector<io::Box>& gt) {
  std::vector<const io::Box*> boxes;
  for (const io::Box& b : gt)
    if (b.camera.empty() || b.camera == "event") boxes.push_back(&b);
  std::stable_sort(boxes.begin(), boxes.end(), [](const io::Box* a, const io::Box* b) { return a->t_us < b->t_us; });
  return boxes;
}

std::optional<cv::Rect2d> SweptGtBox(const std::vector<const io::Box*>& boxes, int64_t t0, int64_t t1, int64_t tol) {
  // The obstacle as the event image shows it: the region it swept over the window.
  auto it = std::lower_bound(boxes.begin(), boxes.end(), t0 - tol, [](const io::Box* b, int64_t t) { return b->t_us < t; });
  std::optional<cv::Rect2d> g;
  for (; it != boxes.end() && (*it)->t_us <= t1 + tol; ++it) {
    const cv::Rect2d r((*it)->x, (*it)->y, (*it)->w, (*it)->h);
    g = g ? (*g | r) : r;
  }
  return g;
}

ObstacleScore ScoreObstacleWindows(const std::vector<detect::ObstacleWindow>& windows, const std::vector<io::Box>& gt,
                                   int64_t gt_tol_us) {
  ObstacleScore s;
  s.windows = windows.size();
  double chi_sum = 0, iou_sum = 0;
  s.chi_min = std::numeric_limits<double>::infinity();
  s.chi_max = -std::numeric_limits<double>::infinity();
  const std::vector<const io::Box*> boxes = EventCameraBoxesByTime(gt);
  for (const detect::ObstacleWindow& w : windows) {
    const std::optional<cv::Rect2d> swept = SweptGtBox(boxes, w.t0_us, w.t1_us, gt_tol_us);
    if (!swept) {
      if (w.box) ++s.false_alarms;
      continue;
    }
    const cv::Rect2d& g = *swept;
    ++s.with_obstacle;
    if (!w.ran) continue;
    ++s.nor;
    if (w.box && DetectsObstacle(*w.box, g)) {
      ++s.nod;
      iou_sum += BoxIoU(*w.box, g);
    }
    if (!w.image.empty()) {
      const double chi = RelativeContrast(w.image, g);
      if (std::isfinite(chi)) {
        ++s.chi_count;
        chi_sum += chi;
        s.chi_min = std::min(s.chi_min, chi);
        s.chi_max = std::max(s.chi_max, chi);
      }
    }
  }
  s.accuracy = s.nor ? static_cast<double>(s.nod) / static_cast<double>(s.nor) : 0.0;
  s.mean_iou = s.nod ? iou_sum / static_cast<double>(s.nod) : 0.0;
  if (s.chi_count) {
    s.chi_mean = chi_sum / static_cast<double>(s.chi_count);
  } else {
    s.chi_min = s.chi_max = 0;
  }
  return s;
}

}  // namespace saccade::eval
