#include "engine/repr/linear_time_surface.h"

#include <cmath>
#include <vector>
#include <opencv2/imgproc.hpp>

namespace saccade::repr {

LinearTimeSurface BuildLinearTimeSurface(const motion::WindowEvents& ev, const motion::PixelRoi& roi,
                                         const LtsOptions& opt) {
  LinearTimeSurface s;
  s.roi = roi;
  const int w = std::max(1, roi.width()), h = std::max(1, roi.height());
  s.empty_value = 0.5 * ev.span_s;
  s.raw = cv::Mat(h, w, CV_32F, cv::Scalar(static_cast<float>(s.empty_value)));
  s.count = cv::Mat::zeros(h, w, CV_32S);
  // Time and count side by side: one cache line per pixel visit.
  struct Cell {
    float t;
    int count;
  };
  std::vector<Cell> cells(static_cast<size_t>(w) * static_cast<size_t>(h), Cell{static_cast<float>(s.empty_value), 0});
  const int8_t want = opt.polarity == PolaritySelect::kOn ? 1 : -1;
  const bool both = opt.polarity == PolaritySelect::kBoth;
  for (size_t i = 0; i < ev.size(); ++i) {
    if (!both && ev.polarity[i] != want) continue;
    const int u = ev.col[i] - roi.x0, v = ev.row[i] - roi.y0;
    if (ev.col[i] < 0 || ev.row[i] < 0 || u < 0 || v < 0 || u >= w || v >= h) continue;
    Cell& c = cells[static_cast<size_t>(v) * static_cast<size_t>(w) + static_cast<size_t>(u)];
    float t = -ev.dt[i];  // t_k - t_ref
    if (t == 0.0f) t = 1e-10f;
    if (c.count == 0 || std::fabs(t) < std::fabs(c.t)) c.t = t;
    ++c.count;
  }
  float* T = s.raw.ptr<float>();
  int* C = s.count.ptr<int>();
  for (size_t k = 0; k < cells.size(); ++k) {
    T[k] = cells[k].t;
    C[k] = cells[k].count;
  }
  if (opt.smooth) {
    cv::Mat m, b;
    cv::medianBlur(s.raw, m, 3);
    if (opt.bilateral_diameter > 0)
      cv::bilateralFilter(m, b, opt.bilateral_diameter, opt.bilateral_sigma_time_s, opt.bilateral_sigma_space_px);
    else
      b = m;
    if (opt.gaussian_sigma_px > 0) cv::GaussianBlur(b, s.smoothed, cv::Size(0, 0), opt.gaussian_sigma_px);
    else s.smoothed = b;
  }
  return s;
}

}  // namespace saccade::repr
