#include "engine/motion/normal_flow.h"

#include <algorithm>
#include <cmath>

namespace saccade::motion {

PixelEventIndex::PixelEventIndex(const WindowEvents& ev, const PixelRoi& roi) : roi_(roi) {
  const int w = std::max(0, roi.width()), h = std::max(0, roi.height());
  const uint32_t cells = static_cast<uint32_t>(w) * static_cast<uint32_t>(h);
  const size_t n = ev.size();
  // Time order inside each pixel comes for free from events in recording order, or
  // sorted by row and in recording order within a row (as MakeWindow leaves them).
  bool by_time = true, by_row_then_time = true;
  for (size_t i = 1; i < n; ++i) {
    const bool later = ev.dt[i] <= ev.dt[i - 1];
    by_time &= later;
    by_row_then_time &= (ev.row[i] > ev.row[i - 1]) | ((ev.row[i] == ev.row[i - 1]) & later);
  }
  if (by_row_then_time && n > 0) {
    BuildByRows(ev);
    return;
  }
  // Any order: one counting sort over the whole ROI. Events outside it go to a
  // spare cell past the end; no data-dependent branches.
  const auto cell_of = [&](size_t i) -> uint32_t {
    const int u = ev.col[i] - roi.x0, v = ev.row[i] - roi.y0;
    const bool in = (ev.col[i] >= 0) & (ev.row[i] >= 0) & (static_cast<unsigned>(u) < static_cast<unsigned>(w)) &
                    (static_cast<unsigned>(v) < static_cast<unsigned>(h));
    return in ? static_cast<uint32_t>(v) * static_cast<uint32_t>(w) + static_cast<uint32_t>(u) : cells;
  };
  start_.assign(static_cast<size_t>(cells) + 2, 0);
  for (size_t i = 0; i < n; ++i) ++start_[cell_of(i) + 1];
  for (uint32_t c = 0; c <= cells; ++c) start_[c + 1] += start_[c];
  times_.resize(start_[cells]);
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t k = fill[cell_of(i)]++;
    if (k < times_.size()) times_[k] = -ev.dt[i];
  }
  if (!by_time)
    for (uint32_t c = 0; c < cells; ++c) std::sort(times_.data() + start_[c], times_.data() + start_[c + 1]);
  start_.pop_back();
}

void PixelEventIndex::BuildByRows(const WindowEvents& ev) {
  // Each image row's events are one run: a counting sort by column per run, whose
  // counters stay in L1 and whose output is one contiguous stretch.
  const int w = roi_.width(), h = roi_.height();
  const size_t n = ev.size();
  start_.assign(static_cast<size_t>(w) * static_cast<size_t>(h) + 1, 0);
  times_.resize(n);
  std::vector<uint32_t> pos(static_cast<size_t>(w) + 2);
  uint32_t base = 0;
  int filled_rows = 0;  // ROI rows whose cell starts are set
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j < n && ev.row[j] == ev.row[i]) ++j;
    const int v = ev.row[i] - roi_.y0;
    if (ev.row[i] >= 0 && v >= 0 && v < h) {
      for (; filled_rows < v; ++filled_rows)
        std::fill_n(start_.begin() + static_cast<ptrdiff_t>(filled_rows) * w, w, base);
      // pos[u + 1]: events at column u; pos[w + 1]: outside the ROI's columns.
      std::fill(pos.begin(), pos.end(), 0u);
      const auto slot = [&](size_t k) -> size_t {
        const int u = ev.col[k] - roi_.x0;
        const bool in = (ev.col[k] >= 0) & (static_cast<unsigned>(u) < static_cast<unsigned>(w));
        return in ? static_cast<size_t>(u) : static_cast<size_t>(w);
      };
      for (size_t k = i; k < j; ++k) ++pos[slot(k) + 1];
      uint32_t* row_start = start_.data() + static_cast<size_t>(v) * static_cast<size_t>(w);
      pos[0] = base;
      for (int u = 0; u < w; ++u) {
        row_start[u] = pos[static_cast<size_t>(u)];
        pos[static_cast<size_t>(u) + 1] += pos[static_cast<size_t>(u)];
      }
      const uint32_t row_end = pos[static_cast<size_t>(w)];
      for (size_t k = i; k < j; ++k) {
        const size_t u = slot(k);
        if (u < static_cast<size_t>(w)) times_[pos[u]++] = -ev.dt[k];
      }
      base = row_end;
      filled_rows = v + 1;
    }
    i = j;
  }
  for (; filled_rows < h; ++filled_rows) std::fill_n(start_.begin() + static_cast<ptrdiff_t>(filled_rows) * w, w, base);
  start_.back() = base;
  times_.resize(base);
}

namespace {

// At most one sample per pixel of a (2r+1)^2 window (r <= 16).
constexpr int kMaxSamples = (2 * 16 + 1) * (2 * 16 + 1);

struct PlaneSamples {
  double X[kMaxSamples], Y[kMaxSamples], T[kMaxSamples], N[kMaxSamples];
  int m = 0, events = 0;
};

std::optional<NormalFlow> FitPlane(const PlaneSamples& smp, double t_centre_s, double band,
                                   const NormalFlowOptions& opt) {
  const double *X = smp.X, *Y = smp.Y, *T = smp.T, *N = smp.N;
  const int m = smp.m, events = smp.events;
  if (events < opt.min_events || m < 6) return std::nullopt;
  double p[3] = {0, 0, 0};  // A, B, C
  double scale = band, rms = 0;
  for (int it = 0; it <= opt.irls_iterations; ++it) {
    double sxx = 0, sxy = 0, sx = 0, syy = 0, sy = 0, s1 = 0, sxt = 0, syt = 0, st = 0, wsum = 0, r2 = 0;
    // Cauchy weights N s^2 / (s^2 + r^2) after the first pass (s = infinity: plain least squares).
    const double s2 = it > 0 ? scale * scale : 0.0, p0 = p[0], p1 = p[1], p2 = p[2];
    const bool reweight = it > 0;
#pragma omp simd reduction(+ : sxx, sxy, sx, syy, sy, s1, sxt, syt, st, wsum, r2)
    for (int k = 0; k < m; ++k) {
      const double res = X[k] * p0 + Y[k] * p1 + p2 - T[k];
      const double w = reweight ? N[k] * s2 / (s2 + res * res) : N[k];
      wsum += w;
      r2 += w * res * res;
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

}  // namespace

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
  PlaneSamples smp;
  const int rr = std::min(r, 16);
  const float lo = static_cast<float>(t_centre_s - band), hi = static_cast<float>(t_centre_s + band);
  // Per pixel, the events inside the band are a run of its time-ordered list.
  for (int dy = -rr; dy <= rr; ++dy)
    for (int dx = -rr; dx <= rr; ++dx) {
      const float* b = index.begin(u + dx, v + dy);
      const float* e = index.end(u + dx, v + dy);
      const float* first = std::lower_bound(b, e, lo);
      const float* last = std::upper_bound(first, e, hi);
      const int cnt = static_cast<int>(last - first);
      if (cnt == 0) continue;
      double sum = 0;
      for (const float* it = first; it != last; ++it) sum += *it;
      smp.X[smp.m] = dx;
      smp.Y[smp.m] = dy;
      smp.T[smp.m] = sum / cnt - t_centre_s;
      smp.N[smp.m] = cnt;
      ++smp.m;
      smp.events += cnt;
    }
  return FitPlane(smp, t_centre_s, band, opt);
}

}  // namespace saccade::motion
