#include "engine/repr/linear_time_surface.h"

#include <algorithm>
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
  // Time and count side by side: one cache line per pixel visit. The loop has no
  // data-dependent branch (polarities and "nearer in time" are random, and a
  // mispredicted branch per event would cost more than the rest of the loop):
  // events that are skipped land in a spare cell past the end.
  struct Cell {
    float t;
    int count;
  };
  const size_t n_cells = static_cast<size_t>(w) * static_cast<size_t>(h);
  std::vector<Cell> cells(n_cells + 1, Cell{static_cast<float>(s.empty_value), 0});
  const int8_t want = opt.polarity == PolaritySelect::kOn ? 1 : -1;
  const bool both = opt.polarity == PolaritySelect::kBoth;
  const int16_t* col = ev.col.data();
  const int16_t* row = ev.row.data();
  const int8_t* pol = ev.polarity.data();
  const float* dt = ev.dt.data();
  for (size_t i = 0, n = ev.size(); i < n; ++i) {
    const int u = col[i] - roi.x0, v = row[i] - roi.y0;
    const bool keep = (both | (pol[i] == want)) & (col[i] >= 0) & (row[i] >= 0) &
                      (static_cast<unsigned>(u) < static_cast<unsigned>(w)) &
                      (static_cast<unsigned>(v) < static_cast<unsigned>(h));
    const size_t k = keep ? static_cast<size_t>(v) * static_cast<size_t>(w) + static_cast<size_t>(u) : n_cells;
    Cell& c = cells[k];
    float t = -dt[i];  // t_k - t_ref
    t = (t == 0.0f) ? 1e-10f : t;
    const bool nearer = (c.count == 0) | (std::fabs(t) < std::fabs(c.t));
    c.t = nearer ? t : c.t;
    ++c.count;
  }
  float* T = s.raw.ptr<float>();
  int* C = s.count.ptr<int>();
  for (size_t k = 0; k < n_cells; ++k) {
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

cv::Mat LinearTimeSurfaceImage(const EventSpan& window, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(38, 27, 22));  // the views' background (BGR)
  if (window.empty() || width <= 0 || height <= 0) return img;
  const motion::Undistorter ideal(width, height, motion::PixelFrame::ImageCentre(width, height));
  const motion::WindowEvents ev = motion::MakeWindow(window, ideal);
  const LinearTimeSurface lts = BuildLinearTimeSurface(ev, motion::PixelRoi{0, 0, width, height});
  const cv::Mat& S = lts.surface();
  const double half = lts.empty_value > 0 ? lts.empty_value : 1.0;  // T / 2
  for (int y = 0; y < height; ++y) {
    const float* s = S.ptr<float>(y);
    cv::Vec3b* o = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      // Where the smoothing left the empty value (+T/2), no event is near.
      if (std::fabs(s[x] - lts.empty_value) < 0.02 * half) continue;
      // t - t_ref in [-T/2, T/2]: blue (earlier) through white to red (later).
      const double f = std::clamp(s[x] / half, -1.0, 1.0);
      const double a = 1.0 - std::fabs(f);
      const auto c = [&](double full) { return cv::saturate_cast<uint8_t>(255.0 * a + full * (1.0 - a)); };
      o[x] = f < 0 ? cv::Vec3b(c(255), c(60), c(40)) : cv::Vec3b(c(40), c(60), c(255));
    }
  }
  return img;
}

}  // namespace saccade::repr
