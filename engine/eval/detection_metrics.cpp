#include "engine/eval/detection_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/eval/coco.h"

namespace saccade::eval {

bool DetectsObstacle(const cv::Rect2d& d, const cv::Rect2d& gt) {
  const cv::Point2d c(d.x + d.width / 2, d.y + d.height / 2);
  const bool inside = c.x >= gt.x && c.x <= gt.x + gt.width && c.y >= gt.y && c.y <= gt.y + gt.height;
  return inside || BoxIou({d.x, d.y, d.width, d.height}, {gt.x, gt.y, gt.width, gt.height}, false) >= 0.5;
}

namespace {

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

}  // namespace

ObstacleScore ScoreObstacleWindows(const std::vector<detect::ObstacleWindow>& windows, const std::vector<io::Box>& gt,
                                   int64_t gt_tol_us) {
  ObstacleScore s;
  s.windows = windows.size();
  double chi_sum = 0, iou_sum = 0;
  s.chi_min = std::numeric_limits<double>::infinity();
  s.chi_max = -std::numeric_limits<double>::infinity();
  const std::vector<const io::Box*> boxes = EventCameraBoxesByTime(gt);
  s.chi_per_window.assign(windows.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < windows.size(); ++i) {
    const detect::ObstacleWindow& w = windows[i];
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
      iou_sum += BoxIou({w.box->x, w.box->y, w.box->width, w.box->height}, {g.x, g.y, g.width, g.height}, false);
    }
    if (!w.image.empty()) {
      const double chi = detect::RoiContrast(w.image, g);
      s.chi_per_window[i] = chi;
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
