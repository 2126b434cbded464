#include "engine/detect/box_transfer.h"

#include <algorithm>
#include <limits>

namespace saccade::detect {

std::optional<Eigen::Vector2d> TransferPoint(const Eigen::Vector2d& event_px, const Rig& rig, const BoxTransfer& t) {
  const Eigen::Vector3d ray = rig.event_camera.unproject(event_px);
  Eigen::Vector3d in_rgb;
  if (t.at_infinity) {
    in_rgb = rig.rgb_from_event.rotation * ray;
  } else {
    if (ray.z() <= 1e-9) return std::nullopt;
    in_rgb = rig.rgb_from_event.apply(ray * (t.depth_m / ray.z()));
  }
  return rig.rgb_camera.project(in_rgb);
}

std::optional<cv::Rect2d> TransferBox(const cv::Rect2d& box, const Rig& rig, const BoxTransfer& t) {
  constexpr int kPerSide = 8;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  bool any = false;
  const auto add = [&](double u, double v) {
    const auto p = TransferPoint(Eigen::Vector2d(u, v), rig, t);
    if (!p) return;
    x0 = std::min(x0, p->x()), y0 = std::min(y0, p->y()), x1 = std::max(x1, p->x()), y1 = std::max(y1, p->y());
    any = true;
  };
  for (int k = 0; k <= kPerSide; ++k) {
    const double f = static_cast<double>(k) / kPerSide;
    add(box.x + f * box.width, box.y);
    add(box.x + f * box.width, box.y + box.height);
    add(box.x, box.y + f * box.height);
    add(box.x + box.width, box.y + f * box.height);
  }
  if (!any) return std::nullopt;
  const cv::Rect2d padded(x0 - t.padding_px, y0 - t.padding_px, x1 - x0 + 2 * t.padding_px, y1 - y0 + 2 * t.padding_px);
  const cv::Rect2d clipped = padded & cv::Rect2d(0, 0, rig.rgb_camera.width(), rig.rgb_camera.height());
  if (clipped.area() <= 0) return std::nullopt;
  return clipped;
}

}  // namespace saccade::detect
