#include "engine/motion/normal_flow.h"

#include <algorithm>
#include <cmath>

namespace saccade::motion {

PixelEventIndex::PixelEventIndex(const WindowEvents& ev, const PixelRoi& roi) : roi_(roi) {
  const int w = std::max(0, roi.width()), h = std::max(0, roi.height());
  const size_t cells = static_cast<size_t>(w) * static_cast<size_t>(h);
  start_.assign(cells + 1, 0);
  const auto cell = [&](size_t i) -> int64_t {
    const int u = ev.col[i] - roi.x0, v = ev.row[i] - roi.y0;
    if (ev.col[i] < 0 || ev.row[i] < 0 || u < 0 || v < 0 || u >= w || v >= h) return -1;
    return static_cast<int64_t>(v) * w + u;
  };
  for (size_t i = 0; i < ev.size(); ++i)
    if (const int64_t c = cell(i); c >= 0) ++start_[static_cast<size_t>(c) + 1];
  for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  times_.resize(start_[cells]);
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < ev.size(); ++i)
    if (const int64_t c = cell(i); c >= 0) times_[fill[static_cast<size_t>(c)]++] = -ev.dt[i];
  // Time order inside each pixel (already so for windows in recording order).
  for (size_t c = 0; c < cells; ++c) {
    float* b = times_.data() + start_[c];
    float* e = times_.data() + start_[c + 1];
    if (!std::is_sorted(b, e)) std::sort(b, e);
  }
}

std::optional<NormalFlow> FitNormalFlow(const PixelEventIndex& index, int u, int v, double t_centre_s,
                                        double gradient_hint, const NormalFlowOptions& opt) {
  const PixelRoi& roi = index.roi();
  const int r = opt.radius_px;
  if (u - r < 0 || v - r < 0 || u + r >= roi.width() || v + r >= roi.height()) return std::nullopt;
  const double band = std::max(opt.min_band_s, opt.band_px * gradient_hint);
  // One sample per pixel of the window: the mean time of its events inside the band,
  // weighted by their number (the same fit as to every event, on at most 81 rows;
  // picking one event per pixel instead, e.g. the nearest in time, would bias the
  // times towards the centre's and the flow towards higher speeds).
  constexpr int kMax = (2 * 16 + 1) * (2 * 16 + 1);
  double X[kMax], Y[kMax], T[kMax], N[kMax];
  int m = 0, events = 0;
  const int rr = std::min(r, 16);
  const float lo = static_cast<float>(t_centre_s - band), hi = static_cast<float>(t_centre_s + band);
  for (int dy = -rr; dy <= rr; ++dy)
    for (int dx = -rr; dx <= rr; ++dx) {
      const float* b = index.begin(u + dx, v + dy);
      const float* e = index.end(u + dx, v + dy);
      if (b == e) continue;
      double sum = 0;
      int cnt = 0;
      for (const float* it = std::lower_bound(b, e, lo); it != e && *it <= hi; ++it) {
        sum += *it;
        ++cnt;
      }
      if (cnt == 0) continue;
      X[m] = dx;
      Y[m] = dy;
      T[m] = sum / cnt - t_centre_s;
      N[m] = cnt;
      ++m;
      events += cnt;
    }
  if (events < opt.min_events || m < 6) return std::nullopt;
  double p[3] = {0, 0, 0};  // A, B, C
  double scale = band, rms = 0;
  for (int it = 0; it <= opt.irls_iterations; ++it) {
    double sxx = 0, sxy = 0, sx = 0, syy = 0, sy = 0, s1 = 0, sxt = 0, syt = 0, st = 0, wsum = 0, r2 = 0;
    for (int k = 0; k < m; ++k) {
      double w = N[k];
      if (it > 0) {
        const double res = X[k] * p[0] + Y[k] * p[1] + p[2] - T[k];
        w *= 1.0 / (1.0 + (res / scale) * (res / scale));
        wsum += w;
        r2 += w * res * res;
      }
      const double wx = w * X[k], wy = w * Y[k];
      sxx += wx * X[k]; sxy += wx * Y[k]; sx += wx;
      syy += wy * Y[k]; sy += wy; s1 += w;
      sxt += wx * T[k]; syt += wy * T[k]; st += w * T[k];
    }
    if (it > 0) {
      rms = std::sqrt(r2 / std::max(wsum, 1e-12));
      scale = std::max(opt.min_scale_s, 1.5 * rms);
    }
    // The symmetric 3x3 normal equations by Cramer's rule.
    const double c00 = syy * s1 - sy * sy, c01 = sx * sy - sxy * s1, c02 = sxy * sy - syy * sx;
    const double det = sxx * c00 + sxy * c01 + sx * c02;
    if (!(std::fabs(det) > 1e-9 * std::max(1.0, s1 * s1 * s1))) return std::nullopt;
    const double c11 = sxx * s1 - sx * sx, c12 = sxy * sx - sxx * sy, c22 = sxx * syy - sxy * sxy;
    p[0] = (c00 * sxt + c01 * syt + c02 * st) / det;
    p[1] = (c01 * sxt + c11 * syt + c12 * st) / det;
    p[2] = (c02 * sxt + c12 * syt + c22 * st) / det;
  }
  const double g2 = p[0] * p[0] + p[1] * p[1];
  if (!(g2 > 0) || 1.0 / std::sqrt(g2) > opt.max_speed_px_s) return std::nullopt;
  NormalFlow f;
  f.a = p[0];
  f.b = p[1];
  f.t = t_centre_s + p[2];
  f.nx = p[0] / g2;
  f.ny = p[1] / g2;
  f.rms_s = rms;
  f.events = events;
  return f;
}

}  // namespace saccade::motion
