#include "engine/ttc/scale_search.h"

#include <algorithm>
#include <cmath>

namespace saccade::ttc {

TvAffineSharpness::TvAffineSharpness(const motion::WindowEvents& ev, const motion::PixelRoi& roi, size_t max_events)
    : w_(roi.width()), h_(roi.height()), fx_(ev.frame.fx), fy_(ev.frame.fy) {
  const motion::PixelFrame& f = ev.frame;
  const size_t cap = std::max<size_t>(1, max_events);
  const size_t stride = std::max<size_t>(1, (ev.size() + cap - 1) / cap);
  const size_t n = (ev.size() + stride - 1) / stride;
  // Windows come sorted by image row (motion::SortByRow), so the votes sweep the image once.
  u_.resize(n), v_.resize(n), px_.resize(n), py_.resize(n), dt_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t k = i * stride;
    px_[i] = static_cast<float>(f.fx * ev.x[k]), py_[i] = static_cast<float>(f.fy * ev.y[k]);
    u_[i] = static_cast<float>(px_[i] + f.cx - roi.x0), v_[i] = static_cast<float>(py_[i] + f.cy - roi.y0);
    dt_[i] = ev.dt[k];
  }
  ax_.resize(n), ay_.resize(n), base_.resize(n);
  thread_local std::vector<float> image;
  image.assign(static_cast<size_t>(std::max(0, w_)) * std::max(0, h_), 0.0f);
  image_ = &image;
}

double TvAffineSharpness::operator()(const Eigen::Vector3d& a) {
  ++evaluations_;
  if (w_ < 2 || h_ < 2 || u_.empty()) return 0;
  // W = p + (a_z p - a_xy) dt (WarpT) in pixels: q = (u, v) + (a_z (px, py) - f a_xy) dt.
  const float az = static_cast<float>(a.z());
  const float bx = static_cast<float>(fx_ * a.x()), by = static_cast<float>(fy_ * a.y());
  const float wmax = static_cast<float>(w_ - 1), hmax = static_cast<float>(h_ - 1);
  const size_t n = u_.size();
  const float* __restrict u = u_.data();
  const float* __restrict v = v_.data();
  const float* __restrict px = px_.data();
  const float* __restrict py = py_.data();
  const float* __restrict dt = dt_.data();
  float* __restrict ax = ax_.data();
  float* __restrict ay = ay_.data();
  int32_t* __restrict base = base_.data();
  // Positions and weights first, in a loop the compiler vectorises; the votes, which
  // may hit one pixel in turn, after.
  for (size_t k = 0; k < n; ++k) {
    const float qx = u[k] + (az * px[k] - bx) * dt[k], qy = v[k] + (az * py[k] - by) * dt[k];
    const float fx = std::floor(qx), fy = std::floor(qy);
    const bool inside = (fx >= 0) & (fy >= 0) & (fx < wmax) & (fy < hmax);
    ax[k] = qx - fx, ay[k] = qy - fy;
    base[k] = inside ? static_cast<int32_t>(fy) * w_ + static_cast<int32_t>(fx) : -1;
  }
  // A vote of w on a pixel holding I adds w (2 I + w) to the sum of squares.
  float* img = image_->data();
  double sq[4] = {0, 0, 0, 0};
  size_t inside = 0;
  for (size_t k = 0; k < n; ++k) {
    const int32_t b = base[k];
    if (b < 0) continue;
    ++inside;
    const float x1 = ax[k], y1 = ay[k], x0 = 1 - x1, y0 = 1 - y1;
    float* p0 = img + b;
    float* p1 = p0 + w_;
    const float w00 = x0 * y0, w01 = x1 * y0, w10 = x0 * y1, w11 = x1 * y1;
    sq[0] += static_cast<double>(w00 * (2 * p0[0] + w00));
    sq[1] += static_cast<double>(w01 * (2 * p0[1] + w01));
    p0[0] += w00, p0[1] += w01;
    sq[2] += static_cast<double>(w10 * (2 * p1[0] + w10));
    sq[3] += static_cast<double>(w11 * (2 * p1[1] + w11));
    p1[0] += w10, p1[1] += w11;
  }
  for (size_t k = 0; k < n; ++k) {  // the image back to zero
    const int32_t b = base[k];
    if (b < 0) continue;
    img[b] = img[b + 1] = img[b + w_] = img[b + w_ + 1] = 0.0f;
  }
  const double pixels = static_cast<double>(w_) * h_;
  const double mean = static_cast<double>(inside) / pixels;
  return ((sq[0] + sq[1]) + (sq[2] + sq[3])) / pixels - mean * mean;
}

ScaleSearch SharpestScale(TvAffineSharpness& f, const Eigen::Vector3d& a, const ScaleSearchOptions& o,
                          std::optional<double> start) {
  ScaleSearch out;
  out.start = out.sharpness = start ? *start : f(a);
  if (o.iterations <= 0 || !(o.max_scale > o.min_scale) || f.events() == 0) return out;
  const auto at = [&](double s) {
    const double value = f(s * a);
    if (value > out.sharpness) out.sharpness = value, out.scale = s;
    return value;
  };
  // Golden-section search of the bracket; the best point seen wins, and only when it
  // is sharper than the estimate itself.
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = o.min_scale, hi = o.max_scale;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = at(x1), f2 = at(x2);
  for (int it = 0; it < o.iterations; ++it) {
    if (f1 > f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = at(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = at(x2);
    }
  }
  // A maximum against the bracket's edge is no maximum found: the sharpness still
  // rises beyond it, as where the motion is not the model's (the estimate stays).
  const double edge = 2 * (hi - lo);
  if (out.scale != 1 && (out.scale < o.min_scale + edge || out.scale > o.max_scale - edge)) {
    out.at_edge = true;
    out.scale = 1, out.sharpness = out.start;
  }
  return out;
}

}  // namespace saccade::ttc
