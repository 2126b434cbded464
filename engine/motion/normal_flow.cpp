#include "engine/motion/normal_flow.h"

#include <algorithm>
#include <array>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace saccade::motion {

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

// Running in-band sums over the n times of one run: sum[k] (of t - tc) and cnt[k]
// over the first k times, for k = 0 .. n. A scalar running sum waits a float add's
// latency per event; four at a time, a prefix sum inside an SSE register, the
// chain is one add per four events.
void RunningBandSums(const float* t, uint32_t n, float lo, float hi, float tc, float* sum, int* cnt) {
  sum[0] = 0;
  cnt[0] = 0;
  uint32_t k = 0;
  float acc = 0;
  int c = 0;
#if defined(__SSE2__)
  const __m128 vlo = _mm_set1_ps(lo), vhi = _mm_set1_ps(hi), vtc = _mm_set1_ps(tc);
  __m128 carry = _mm_setzero_ps();
  __m128i count_carry = _mm_setzero_si128();
  for (; k + 4 <= n; k += 4) {
    const __m128 x = _mm_loadu_ps(t + k);
    const __m128 in = _mm_and_ps(_mm_cmpge_ps(x, vlo), _mm_cmple_ps(x, vhi));
    __m128 v = _mm_and_ps(_mm_sub_ps(x, vtc), in);
    __m128i m = _mm_castps_si128(in);  // -1 in band, 0 outside
    v = _mm_add_ps(v, _mm_castsi128_ps(_mm_slli_si128(_mm_castps_si128(v), 4)));
    v = _mm_add_ps(v, _mm_castsi128_ps(_mm_slli_si128(_mm_castps_si128(v), 8)));
    m = _mm_add_epi32(m, _mm_slli_si128(m, 4));
    m = _mm_add_epi32(m, _mm_slli_si128(m, 8));
    v = _mm_add_ps(v, carry);
    const __m128i counts = _mm_sub_epi32(count_carry, m);
    _mm_storeu_ps(sum + k + 1, v);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(cnt + k + 1), counts);
    carry = _mm_shuffle_ps(v, v, _MM_SHUFFLE(3, 3, 3, 3));
    count_carry = _mm_shuffle_epi32(counts, _MM_SHUFFLE(3, 3, 3, 3));
  }
  acc = sum[k];
  c = cnt[k];
#endif
  for (; k < n; ++k) {
    const bool in = (t[k] >= lo) & (t[k] <= hi);
    acc += in ? t[k] - tc : 0.0f;
    c += in;
    sum[k + 1] = acc;
    cnt[k + 1] = c;
  }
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
  // weighted by their number (the same fit as to every event, on at most (2r+1)^2 rows;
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
    RunningBandSums(times + b, n, lo, hi, tc, run_sum, run_cnt);
    for (int j = 0; j <= 2 * rr; ++j) {
      const uint32_t k0 = st[j] - b, k1 = st[j + 1] - b;
      AddSample(&smp, j - rr, dy, run_sum[k1] - run_sum[k0], run_cnt[k1] - run_cnt[k0]);
    }
  }
  return FitPlane(smp, static_cast<double>(tc), band, opt);  // T is relative to tc
}

namespace {

// The least-squares plane t = a dx + b dy + c through the samples flagged in `use`;
// false when they do not determine it.
bool FitPlaneLs(const float* X, const float* Y, const float* T, const uint8_t* use, int n, double p[3]) {
  double sxx = 0, sxy = 0, sx = 0, syy = 0, sy = 0, s1 = 0, sxt = 0, syt = 0, st = 0;
  for (int k = 0; k < n; ++k) {
    if (!use[k]) continue;
    const double x = X[k], y = Y[k], t = T[k];
    sxx += x * x, sxy += x * y, sx += x, syy += y * y, sy += y, s1 += 1, sxt += x * t, syt += y * t, st += t;
  }
  const double c00 = syy * s1 - sy * sy, c01 = sx * sy - sxy * s1, c02 = sxy * sy - syy * sx;
  const double det = sxx * c00 + sxy * c01 + sx * c02;
  if (!(std::fabs(det) > 1e-6 * std::max(1.0, s1 * s1 * s1))) return false;
  const double c11 = sxx * s1 - sx * sx, c12 = sxy * sx - sxx * sy, c22 = sxx * syy - sxy * sxy;
  p[0] = (c00 * sxt + c01 * syt + c02 * st) / det;
  p[1] = (c01 * sxt + c11 * syt + c12 * st) / det;
  p[2] = (c02 * sxt + c12 * syt + c22 * st) / det;
  return true;
}

// Flags the samples within inlier_px of the plane's edge (time residual <= inlier_px |g|) and counts them.
// The events within tol of the plane t = a x + b y + c, counted (the loop vectorises).
int CountInliers(const float* X, const float* Y, const float* T, int n, double a, double b, double c, double tol) {
  const float fa = static_cast<float>(a), fb = static_cast<float>(b), fc = static_cast<float>(c);
  const float ftol = static_cast<float>(tol);
  int count = 0;
  for (int k = 0; k < n; ++k) count += std::fabs(T[k] - (fa * X[k] + fb * Y[k] + fc)) <= ftol;
  return count;
}

// log k for k = 0..1024 (log 0 is never used).
const std::array<double, 1025>& LogTable() {
  static const std::array<double, 1025> table = [] {
    std::array<double, 1025> t{};
    for (size_t k = 1; k < t.size(); ++k) t[k] = std::log(static_cast<double>(k));
    return t;
  }();
  return table;
}

int MarkInliers(const float* X, const float* Y, const float* T, int n, double a, double b, double c, double tol,
                uint8_t* use) {
  const float fa = static_cast<float>(a), fb = static_cast<float>(b), fc = static_cast<float>(c);
  const float ftol = static_cast<float>(tol);
  int count = 0;
  for (int k = 0; k < n; ++k) {
    const float r = T[k] - (fa * X[k] + fb * Y[k] + fc);
    use[k] = static_cast<uint8_t>(std::fabs(r) <= ftol);
    count += use[k];
  }
  return count;
}

}  // namespace

std::optional<NormalFlow> FitNormalFlowConsensus(const PixelEventIndex& index, int u, int v, double t_centre_s,
                                                 double span_s, const NormalFlowOptions& opt,
                                                 const ConsensusOptions& co) {
  const PixelRoi& roi = index.roi();
  const int r = std::min(opt.radius_px, 16);
  if (u - r < 0 || v - r < 0 || u + r >= roi.width() || v + r >= roi.height()) return std::nullopt;
  // The anchor: the centre pixel's event nearest in time to the expected time.
  const float* c0 = index.begin(u, v);
  const float* c1 = index.end(u, v);
  if (c0 == c1) return std::nullopt;
  float anchor = *c0;
  for (const float* t = c0; t != c1; ++t)
    if (std::fabs(*t - t_centre_s) < std::fabs(anchor - t_centre_s)) anchor = *t;
  // Every event of the window; times relative to the anchor. Windows holding more
  // than max_samples events are subsampled evenly (dense data: every edge is well sampled).
  int total = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const uint32_t* st = index.starts(u - r, v + dy);
    total += static_cast<int>(st[2 * r + 1] - st[0]);
  }
  const int cap = std::min(co.max_samples, 1024);
  const int stride = std::max(1, (total + cap - 1) / cap);
  alignas(16) float X[1024], Y[1024], T[1024];
  uint8_t use[1024], best_use[1024];
  int n = 0, seen = 0;
  const float* times = index.times();
  for (int dy = -r; dy <= r; ++dy) {
    const uint32_t* st = index.starts(u - r, v + dy);
    for (int j = 0; j <= 2 * r; ++j)
      for (uint32_t k = st[j]; k < st[j + 1]; ++k)
        if (seen++ % stride == 0 && n < cap) {
          X[n] = static_cast<float>(j - r);
          Y[n] = static_cast<float>(dy);
          T[n] = times[k] - anchor;
          ++n;
        }
  }
  if (n < co.min_inliers) return std::nullopt;
  // |grad t| bounds: no edge slower than min_speed_px_per_window over the window, none faster than max_speed.
  const double g_max = span_s / std::max(1e-6, co.min_speed_px_per_window);
  const double g_min = 1.0 / opt.max_speed_px_s;
  const long pairs = static_cast<long>(n) * (n - 1) / 2;
  const bool all = pairs <= co.max_hypotheses;
  const int hypotheses = all ? static_cast<int>(pairs) : co.max_hypotheses;
  uint32_t rng = 0x9e3779b9u ^ (static_cast<uint32_t>(u) * 73856093u) ^ (static_cast<uint32_t>(v) * 19349663u);
  const auto next = [&rng]() {  // xorshift32: deterministic, per point
    rng ^= rng << 13, rng ^= rng >> 17, rng ^= rng << 5;
    return rng;
  };
  // A hypothesis scores the log-likelihood ratio of the window's events under a
  // mixture, against all of them spread evenly over the window's time: a share
  // pi = count / n of inliers spread evenly within the plane's time tolerance, the
  // rest over the span,
  //   count log(1 + pi / (1 - pi) span / (2 tol)) + (n - count) log(1 - pi).
  // A steep plane's wide time tolerance takes in other edges' events too and would
  // win on the count alone; the ratio without the mixture, count log(span / (2 tol)),
  // favoured flat planes through the anchor's neighbours where the window holds few
  // events besides the plane's (sparse, slow looming: normal flows 1.5x too fast).
  double best_score = 0, best_a = 0, best_b = 0, best_tol = 0;
  int best = 0;
  const std::array<double, 1025>& log_k = LogTable();
  int i = 0, j = 1;
  for (int h = 0; h < hypotheses; ++h) {
    if (all) {
      if (h > 0 && ++j >= n) ++i, j = i + 1;
    } else {
      i = static_cast<int>(next() % static_cast<uint32_t>(n));
      j = static_cast<int>(next() % static_cast<uint32_t>(n - 1));
      j += j >= i;
    }
    // The plane through the anchor (0, 0, 0) and samples i and j.
    const double det = static_cast<double>(X[i]) * Y[j] - static_cast<double>(X[j]) * Y[i];
    if (std::fabs(det) < 0.5) continue;  // collinear with the centre (or at it)
    const double a = (static_cast<double>(T[i]) * Y[j] - static_cast<double>(T[j]) * Y[i]) / det;
    const double b = (static_cast<double>(X[i]) * T[j] - static_cast<double>(X[j]) * T[i]) / det;
    const double g = std::sqrt(a * a + b * b);  // hypot's care for overflow is not needed here
    if (!(g >= g_min && g <= g_max)) continue;
    const double tol = co.inlier_px * g;
    const int count = CountInliers(X, Y, T, n, a, b, 0.0, tol);
    const int others = std::max(1, n - count);
    const double score = count * std::log(1.0 + static_cast<double>(count) / others * std::max(span_s, 1e-9) / (2 * tol)) +
                         (n - count) * (log_k[static_cast<size_t>(others)] - log_k[static_cast<size_t>(n)]);
    if (score > best_score) best_score = score, best = count, best_a = a, best_b = b, best_tol = tol;
  }
  if (best < co.min_inliers) return std::nullopt;
  MarkInliers(X, Y, T, n, best_a, best_b, 0.0, best_tol, best_use);
  // Least squares on the consensus, its inliers taken again from the refined plane once.
  double p[3];
  if (!FitPlaneLs(X, Y, T, best_use, n, p)) return std::nullopt;
  double g = std::hypot(p[0], p[1]);
  if (!(g >= g_min && g <= g_max)) return std::nullopt;
  const int again = MarkInliers(X, Y, T, n, p[0], p[1], p[2], co.inlier_px * g, use);
  if (again >= co.min_inliers && FitPlaneLs(X, Y, T, use, n, p)) {
    g = std::hypot(p[0], p[1]);
    if (!(g >= g_min && g <= g_max)) return std::nullopt;
  } else {
    std::copy(best_use, best_use + n, use);
  }
  double r2 = 0;
  int m = 0;
  for (int k = 0; k < n; ++k)
    if (use[k]) {
      const double res = T[k] - (p[0] * X[k] + p[1] * Y[k] + p[2]);
      r2 += res * res, ++m;
    }
  const double g2 = p[0] * p[0] + p[1] * p[1];
  NormalFlow f;
  f.a = p[0];
  f.b = p[1];
  f.t = anchor + p[2];
  f.nx = p[0] / g2;
  f.ny = p[1] / g2;
  f.rms_s = std::sqrt(r2 / std::max(1, m));
  f.events = m;
  return f;
}

}  // namespace saccade::motion
