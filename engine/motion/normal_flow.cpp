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
  // counters stay in L1 and whose output is one contiguous stretch. Events outside
  // the ROI's columns count in a spare counter past the row's end.
  const int w = roi_.width(), h = roi_.height();
  const size_t n = ev.size();
  start_.resize(static_cast<size_t>(w) * static_cast<size_t>(h) + 1);
  times_.resize(n);
  std::vector<uint32_t> pos(static_cast<size_t>(w) + 2);
  const int16_t* col = ev.col.data();
  const int16_t* row = ev.row.data();
  const float* dt = ev.dt.data();
  const int x0 = roi_.x0;
  const auto slot = [&](size_t k) -> uint32_t {
    const int u = col[k] - x0;
    return (col[k] >= 0) & (static_cast<unsigned>(u) < static_cast<unsigned>(w))
               ? static_cast<uint32_t>(u)
               : static_cast<uint32_t>(w);
  };
  uint32_t base = 0;
  int filled_rows = 0;  // ROI rows whose cell starts are set
  for (size_t i = 0; i < n;) {
    const int16_t r = row[i];
    const int v = r - roi_.y0;
    size_t j = i;
    if (r < 0 || v < 0 || v >= h) {
      while (j < n && row[j] == r) ++j;
      i = j;
      continue;
    }
    for (; filled_rows < v; ++filled_rows)
      std::fill_n(start_.begin() + static_cast<ptrdiff_t>(filled_rows) * w, w, base);
    // pos[u + 1]: events at column u, found in the same pass as the run's end.
    std::fill(pos.begin(), pos.end(), 0u);
    for (; j < n && row[j] == r; ++j) ++pos[slot(j) + 1];
    uint32_t* row_start = start_.data() + static_cast<size_t>(v) * static_cast<size_t>(w);
    pos[0] = base;
    for (int u = 0; u < w; ++u) {
      row_start[u] = pos[static_cast<size_t>(u)];
      pos[static_cast<size_t>(u) + 1] += pos[static_cast<size_t>(u)];
    }
    const uint32_t row_end = pos[static_cast<size_t>(w)];
    // Events outside the columns are written past the row's end, where the next
    // row overwrites them (and the final resize drops them).
    for (size_t k = i; k < j; ++k) times_[pos[slot(k)]++] = -dt[k];
    base = row_end;
    filled_rows = v + 1;
    i = j;
  }
  for (; filled_rows < h; ++filled_rows)
    std::fill_n(start_.begin() + static_cast<ptrdiff_t>(filled_rows) * w, w, base);
  start_.back() = base;
  times_.resize(base);
}

namespace {

// At most one sample per pixel of a (2r+1)^2 window (r <= 16).
constexpr int kMaxSamples = (2 * 16 + 1) * (2 * 16 + 1);
// Events of one window row gathered on the stack; longer rows (hot pixels) use the heap.
constexpr uint32_t kMaxRowEvents = 1024;

// Per pixel of the window: offset (px), mean time in the band minus the centre's
// (s) and event count. Floats, so that the weighted sums of the fit run four
// samples to an SSE register; the 3x3 solve is in double.
struct PlaneSamples {
  alignas(16) float X[kMaxSamples];
  alignas(16) float Y[kMaxSamples];
  alignas(16) float T[kMaxSamples];
  alignas(16) float N[kMaxSamples];
  int m = 0, events = 0;
};

struct PlaneSums {
  double sxx = 0, sxy = 0, sx = 0, syy = 0, sy = 0, s1 = 0, sxt = 0, syt = 0, st = 0, r2 = 0;
};

// The weighted sums of the normal equations for t = A dx + B dy + C with weights
// N (first pass) or the Cauchy weights N s^2 / (s^2 + r^2) of the residuals of p.
template <bool kReweight>
PlaneSums Accumulate(const PlaneSamples& smp, const double p[3], double s2) {
  const float *X = smp.X, *Y = smp.Y, *T = smp.T, *N = smp.N;
  const float p0 = static_cast<float>(p[0]), p1 = static_cast<float>(p[1]),
              p2 = static_cast<float>(p[2]);
  const float s2f = static_cast<float>(s2);
  float sxx = 0, sxy = 0, sx = 0, syy = 0, sy = 0, s1 = 0, sxt = 0, syt = 0, st = 0, r2 = 0;
#pragma omp simd reduction(+ : sxx, sxy, sx, syy, sy, s1, sxt, syt, st, r2)
  for (int k = 0; k < smp.m; ++k) {
    const float res = X[k] * p0 + Y[k] * p1 + p2 - T[k];
    const float w = kReweight ? N[k] * s2f / (s2f + res * res) : N[k];
    r2 += w * res * res;
    const float wx = w * X[k], wy = w * Y[k];
    sxx += wx * X[k];
    sxy += wx * Y[k];
    sx += wx;
    syy += wy * Y[k];
    sy += wy;
    s1 += w;
    sxt += wx * T[k];
    syt += wy * T[k];
    st += w * T[k];
  }
  return {sxx, sxy, sx, syy, sy, s1, sxt, syt, st, r2};
}

std::optional<NormalFlow> FitPlane(const PlaneSamples& smp, double t_centre_s, double band,
                                   const NormalFlowOptions& opt) {
  if (smp.events < opt.min_events || smp.m < 6) return std::nullopt;
  double p[3] = {0, 0, 0};  // A, B, C
  double scale = band, rms = 0;
  for (int it = 0; it <= opt.irls_iterations; ++it) {
    // Cauchy weights after the first pass (s = infinity: plain least squares).
    const PlaneSums q =
        it > 0 ? Accumulate<true>(smp, p, scale * scale) : Accumulate<false>(smp, p, 0.0);
    if (it > 0) {
      rms = std::sqrt(q.r2 / std::max(q.s1, 1e-12));
      scale = std::max(opt.min_scale_s, 1.5 * rms);
    }
    // The symmetric 3x3 normal equations by Cramer's rule.
    const double c00 = q.syy * q.s1 - q.sy * q.sy, c01 = q.sx * q.sy - q.sxy * q.s1,
                 c02 = q.sxy * q.sy - q.syy * q.sx;
    const double det = q.sxx * c00 + q.sxy * c01 + q.sx * c02;
    if (!(std::fabs(det) > 1e-9 * std::max(1.0, q.s1 * q.s1 * q.s1))) return std::nullopt;
    const double c11 = q.sxx * q.s1 - q.sx * q.sx, c12 = q.sxy * q.sx - q.sxx * q.sy,
                 c22 = q.sxx * q.syy - q.sxy * q.sxy;
    p[0] = (c00 * q.sxt + c01 * q.syt + c02 * q.st) / det;
    p[1] = (c01 * q.sxt + c11 * q.syt + c12 * q.st) / det;
    p[2] = (c02 * q.sxt + c12 * q.syt + c22 * q.st) / det;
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
  f.events = smp.events;
  return f;
}

void AddSample(PlaneSamples* smp, int dx, int dy, double sum, int cnt) {
  smp->X[smp->m] = static_cast<float>(dx);
  smp->Y[smp->m] = static_cast<float>(dy);
  smp->T[smp->m] = static_cast<float>(sum / std::max(cnt, 1));
  smp->N[smp->m] = static_cast<float>(cnt);
  smp->m += cnt > 0;
  smp->events += cnt;
}

}  // namespace

std::optional<NormalFlow> FitNormalFlow(const PixelEventIndex& index, int u, int v,
                                        double t_centre_s, double gradient_hint,
                                        const NormalFlowOptions& opt) {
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
  const float lo = static_cast<float>(t_centre_s - band),
              hi = static_cast<float>(t_centre_s + band);
  const float tc = static_cast<float>(t_centre_s);
  const float* times = index.times();
  // The pixels of a window row are one run of the index. One pass over the run
  // keeps running in-band counts and sums (times relative to the centre's); each
  // pixel's are the difference at its two ends. The per-pixel event lists are short
  // (a few events), so searching each would mostly pay for mispredicted branches.
  // Runs longer than the stack buffers (hot pixels) use heap ones.
  float stack_sum[kMaxRowEvents + 1];
  int stack_cnt[kMaxRowEvents + 1];
  std::vector<float> heap_sum;
  std::vector<int> heap_cnt;
  for (int dy = -rr; dy <= rr; ++dy) {
    const uint32_t* st = index.starts(u - rr, v + dy);  // 2rr + 2 pixel boundaries
    const uint32_t b = st[0], n = st[2 * rr + 1] - b;
    float* run_sum = stack_sum;
    int* run_cnt = stack_cnt;
    if (n > kMaxRowEvents) {
      heap_sum.resize(n + 1);
      heap_cnt.resize(n + 1);
      run_sum = heap_sum.data();
      run_cnt = heap_cnt.data();
    }
    float acc = 0;
    int cnt = 0;
    run_sum[0] = 0;
    run_cnt[0] = 0;
    for (uint32_t k = 0; k < n; ++k) {
      const float t = times[b + k];
      const bool in = (t >= lo) & (t <= hi);
      acc += in ? t - tc : 0.0f;
      cnt += in;
      run_sum[k + 1] = acc;
      run_cnt[k + 1] = cnt;
    }
    for (int j = 0; j <= 2 * rr; ++j) {
      const uint32_t k0 = st[j] - b, k1 = st[j + 1] - b;
      AddSample(&smp, j - rr, dy, run_sum[k1] - run_sum[k0], run_cnt[k1] - run_cnt[k0]);
    }
  }
  return FitPlane(smp, static_cast<double>(tc), band, opt);  // T is relative to tc
}

}  // namespace saccade::motion
