#include "engine/motion/window_events.h"

#include <algorithm>

namespace saccade::motion {

PixelRoi PixelRoi::clipped(int w, int h) const {
  PixelRoi r{std::max(0, x0), std::max(0, y0), std::min(w, x1), std::min(h, y1)};
  if (r.x1 < r.x0) r.x1 = r.x0;
  if (r.y1 < r.y0) r.y1 = r.y0;
  return r;
}

Undistorter::Undistorter(const CameraModel& cam)
    : frame_(PixelFrame::Of(cam)), width_(cam.width()), height_(cam.height()) {
  if (cam.distortion_model() == DistortionModel::kNone) return;
  auto table = std::make_shared<std::vector<Eigen::Vector2f>>(static_cast<size_t>(width_) * static_cast<size_t>(height_));
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const Eigen::Vector3d b = cam.unproject(Eigen::Vector2d(x, y));
      (*table)[static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)] =
          Eigen::Vector2f(static_cast<float>(b.x() / b.z()), static_cast<float>(b.y() / b.z()));
    }
  table_ = std::move(table);
}

Undistorter::Undistorter(int width, int height, const PixelFrame& frame)
    : frame_(frame), width_(width), height_(height) {}

void WindowEvents::clear() {
  x.clear(); y.clear(); dt.clear(); polarity.clear(); col.clear(); row.clear();
  span_s = 0;
}

void WindowEvents::reserve(size_t n) {
  x.reserve(n); y.reserve(n); dt.reserve(n); polarity.reserve(n); col.reserve(n); row.reserve(n);
}

void SortByRow(WindowEvents* w) {
  const size_t n = w->size();
  if (n < 2) return;
  int rows = 1;
  for (size_t i = 0; i < n; ++i) rows = std::max(rows, w->row[i] + 2);
  std::vector<uint32_t> start(static_cast<size_t>(rows) + 1, 0);
  for (size_t i = 0; i < n; ++i) ++start[static_cast<size_t>(w->row[i] + 1) + 1];
  for (int r = 0; r < rows; ++r) start[static_cast<size_t>(r) + 1] += start[static_cast<size_t>(r)];
  WindowEvents out;
  out.x.resize(n); out.y.resize(n); out.dt.resize(n); out.polarity.resize(n); out.col.resize(n); out.row.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t k = start[static_cast<size_t>(w->row[i] + 1)]++;
    out.x[k] = w->x[i]; out.y[k] = w->y[i]; out.dt[k] = w->dt[i]; out.polarity[k] = w->polarity[i];
    out.col[k] = w->col[i]; out.row[k] = w->row[i];
  }
  w->x.swap(out.x); w->y.swap(out.y); w->dt.swap(out.dt); w->polarity.swap(out.polarity);
  w->col.swap(out.col); w->row.swap(out.row);
}

WindowEvents MakeWindow(const EventSpan& span, const Undistorter& und, int64_t t_ref_us) {
  WindowEvents w;
  w.frame = und.frame();
  w.image_width = und.width();
  w.image_height = und.height();
  if (span.empty()) {
    w.t_ref_us = t_ref_us == INT64_MIN ? 0 : t_ref_us;
    return w;
  }
  w.t_ref_us = t_ref_us == INT64_MIN ? (span.front().t_us + span.back().t_us) / 2 : t_ref_us;
  w.span_s = static_cast<double>(span.back().t_us - span.front().t_us) * 1e-6;
  w.reserve(span.size());
  for (const Event& e : span) {
    if (e.x >= und.width() || e.y >= und.height()) continue;
    w.push(und.normalised(e.x, e.y), static_cast<float>(static_cast<double>(w.t_ref_us - e.t_us) * 1e-6),
           e.polarity ? int8_t{1} : int8_t{-1});
  }
  SortByRow(&w);
  return w;
}

}  // namespace saccade::motion
