#include "engine/sim/sensor_noise.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "engine/core/cpu_dispatch.h"
#include "engine/core/parallel.h"

#if SACCADE_X86_DISPATCH
#include <immintrin.h>
#endif

// This file is compiled with -ffp-contract=off: the draws must round like the
// standard library's, one operation at a time.  -fno-math-errno and
// -fno-trapping-math let the loops vectorise and change no value.

namespace saccade::sim {

namespace {

constexpr uint32_t kUpper = 0x80000000u;  // MT19937: w = 32, r = 31
constexpr uint32_t kLower = 0x7fffffffu;
constexpr uint32_t kMatrixA = 0x9908b0dfu;
constexpr size_t kN = Mt19937Rounds::kRound, kM = 397;

inline uint32_t Twist(uint32_t cur, uint32_t next, uint32_t far) {
  const uint32_t y = (cur & kUpper) | (next & kLower);
  return far ^ (y >> 1) ^ ((0u - (y & 1u)) & kMatrixA);
}

// std::generate_canonical<float, 24> of one 32-bit output: float(r) / 2^32, and the
// largest float below 1 where that rounds to 1. float(r) is computed from two exact
// halves, so that its one rounding is the conversion's.
inline float Canonical(uint32_t r) {
  const float f = static_cast<float>(static_cast<int32_t>(r >> 16)) * 65536.0f +
                  static_cast<float>(static_cast<int32_t>(r & 0xffffu));
  const float u = f * 0x1p-32f;
  return u >= 1.0f ? 0x1.fffffep-1f : u;
}

// The exact value, as the frame was first defined.
inline uint8_t EncodeExact(float linear, float noise) {
  return cv::saturate_cast<uint8_t>(255.0f * std::pow(std::clamp(linear, 0.0f, 1.0f), 1.0f / 2.2f) + noise);
}

void EncodeBaseline(const float* linear, const float* noise, uint8_t* out, size_t n) {
  for (size_t i = 0; i < n; ++i) out[i] = EncodeExact(linear[i], noise[i]);
}

#if SACCADE_X86_DISPATCH
// a^(1/2.2f) for a in [2^-40, 1], to about 1e-6 relative: log2 a from the exponent
// and the series of atanh((m - 1) / (m + 1)) for the mantissa m in [1/sqrt 2, sqrt 2),
// times 1/2.2, and 2^y as 2^round(y) times a Taylor polynomial of 2^f, |f| <= 1/2.
__attribute__((target("avx2,fma"))) inline __m256 PowGammaAvx2(__m256 a) {
  const __m256i bits = _mm256_castps_si256(a);
  __m256i e = _mm256_sub_epi32(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(127));
  __m256 m = _mm256_castsi256_ps(
      _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(0x007fffff)), _mm256_set1_epi32(0x3f800000)));
  const __m256 big = _mm256_cmp_ps(m, _mm256_set1_ps(1.41421356f), _CMP_GT_OQ);
  m = _mm256_blendv_ps(m, _mm256_mul_ps(m, _mm256_set1_ps(0.5f)), big);
  e = _mm256_sub_epi32(e, _mm256_castps_si256(big));  // the mask is -1 where halved
  const __m256 s = _mm256_div_ps(_mm256_sub_ps(m, _mm256_set1_ps(1.0f)), _mm256_add_ps(m, _mm256_set1_ps(1.0f)));
  const __m256 s2 = _mm256_mul_ps(s, s);
  // log2 m = (2 / ln 2) * (s + s^3/3 + s^5/5 + s^7/7 + s^9/9); s^2 <= 0.0295.
  constexpr float k2Ln2 = 2.8853900817779268f;  // 2 / ln 2
  __m256 poly = _mm256_set1_ps(k2Ln2 / 9.0f);
  poly = _mm256_fmadd_ps(poly, s2, _mm256_set1_ps(k2Ln2 / 7.0f));
  poly = _mm256_fmadd_ps(poly, s2, _mm256_set1_ps(k2Ln2 / 5.0f));
  poly = _mm256_fmadd_ps(poly, s2, _mm256_set1_ps(k2Ln2 / 3.0f));
  poly = _mm256_fmadd_ps(poly, s2, _mm256_set1_ps(k2Ln2));
  const __m256 log2m = _mm256_mul_ps(poly, s);
  const __m256 gamma = _mm256_set1_ps(1.0f / 2.2f);
  const __m256 y = _mm256_fmadd_ps(gamma, log2m, _mm256_mul_ps(gamma, _mm256_cvtepi32_ps(e)));
  const __m256 k = _mm256_round_ps(y, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m256 f = _mm256_sub_ps(y, k);
  // 2^f = sum (f ln 2)^j / j!, j <= 7; the remainder is below 5e-9 for |f| <= 1/2.
  constexpr double kLn2 = 0.69314718055994531;
  __m256 ex = _mm256_set1_ps(static_cast<float>(kLn2 * kLn2 * kLn2 * kLn2 * kLn2 * kLn2 * kLn2 / 5040.0));
  ex = _mm256_fmadd_ps(ex, f, _mm256_set1_ps(static_cast<float>(kLn2 * kLn2 * kLn2 * kLn2 * kLn2 * kLn2 / 720.0)));
  ex = _mm256_fmadd_ps(ex, f, _mm256_set1_ps(static_cast<float>(kLn2 * kLn2 * kLn2 * kLn2 * kLn2 / 120.0)));
  ex = _mm256_fmadd_ps(ex, f, _mm256_set1_ps(static_cast<float>(kLn2 * kLn2 * kLn2 * kLn2 / 24.0)));
  ex = _mm256_fmadd_ps(ex, f, _mm256_set1_ps(static_cast<float>(kLn2 * kLn2 * kLn2 / 6.0)));
  ex = _mm256_fmadd_ps(ex, f, _mm256_set1_ps(static_cast<float>(kLn2 * kLn2 / 2.0)));
  ex = _mm256_fmadd_ps(ex, f, _mm256_set1_ps(static_cast<float>(kLn2)));
  ex = _mm256_fmadd_ps(ex, f, _mm256_set1_ps(1.0f));
  const __m256i scale = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(k), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(ex, _mm256_castsi256_ps(scale));
}

// How far from a rounding boundary (an odd multiple of 1/2) a fast value must be to
// round like the exact one. The fast value's error is below 5e-5 (255 times the power's
// error, at most 1.5e-5 by its test, plus the sum's roundings).
constexpr float kBoundaryMargin = 2e-3f;

__attribute__((target("avx2,fma"))) void EncodeAvx2(const float* linear, const float* noise, uint8_t* out,
                                                     size_t n) {
  const __m256 tiny = _mm256_set1_ps(0x1p-40f), one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256 c255 = _mm256_set1_ps(255.0f), limit = _mm256_set1_ps(0.5f - kBoundaryMargin);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 a = _mm256_loadu_ps(linear + i);
    const __m256 is_zero = _mm256_cmp_ps(a, zero, _CMP_LE_OQ);  // clamped to 0: the power is 0 exactly
    const __m256 in_range = _mm256_cmp_ps(a, tiny, _CMP_GE_OQ);  // false for NaN
    const __m256 p = _mm256_andnot_ps(is_zero, PowGammaAvx2(_mm256_max_ps(_mm256_min_ps(a, one), tiny)));
    const __m256 v = _mm256_fmadd_ps(c255, p, _mm256_loadu_ps(noise + i));
    const __m256 r = _mm256_round_ps(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    const __m256 far = _mm256_cmp_ps(_mm256_and_ps(_mm256_sub_ps(v, r), abs_mask), limit, _CMP_LT_OQ);
    const __m256 ok = _mm256_and_ps(far, _mm256_or_ps(is_zero, in_range));
    const __m256i q = _mm256_cvtps_epi32(v);
    const __m128i q16 = _mm_packs_epi32(_mm256_castsi256_si128(q), _mm256_extracti128_si256(q, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), _mm_packus_epi16(q16, q16));
    const int mask = _mm256_movemask_ps(ok);
    if (mask != 0xff)
      for (int l = 0; l < 8; ++l)
        if (!(mask >> l & 1)) out[i + l] = EncodeExact(linear[i + l], noise[i + l]);
  }
  EncodeBaseline(linear + i, noise + i, out + i, n - i);
}

__attribute__((target("avx2,fma"))) void GammaPowerAvx2(const float* a, float* p, size_t n) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8) _mm256_storeu_ps(p + i, PowGammaAvx2(_mm256_loadu_ps(a + i)));
  float la[8] = {1, 1, 1, 1, 1, 1, 1, 1}, lp[8];
  std::copy(a + i, a + n, la);
  _mm256_storeu_ps(lp, PowGammaAvx2(_mm256_loadu_ps(la)));
  std::copy(lp, lp + (n - i), p + i);
}
#endif

using EncodeFn = void (*)(const float*, const float*, uint8_t*, size_t);

}  // namespace

Mt19937Rounds::Mt19937Rounds(std::initializer_list<uint32_t> seed) {
  // std::seed_seq::generate as [rand.util.seedseq] defines it, for the 624 words,
  // with the indices wrapped by hand (no divisions).
  constexpr size_t n = kRound, t = 11, p = (n - t) / 2, q = p + t;
  const uint32_t* v = seed.begin();
  const size_t s = seed.size(), m = std::max(s + 1, n);
  const auto mix = [](uint32_t z) { return z ^ (z >> 27); };
  std::fill(x_, x_ + n, 0x8b8b8b8bu);
  size_t i = 0, ip = p, iq = q, im = n - 1;  // k, k + p, k + q, k - 1, each modulo n
  const auto advance = [&] {
    im = i;
    i = i + 1 == n ? 0 : i + 1, ip = ip + 1 == n ? 0 : ip + 1, iq = iq + 1 == n ? 0 : iq + 1;
  };
  for (size_t k = 0; k < m; ++k, advance()) {
    const uint32_t r1 = 1664525u * mix(x_[i] ^ x_[ip] ^ x_[im]);
    const uint32_t r2 = r1 + (k == 0 ? static_cast<uint32_t>(s)
                                     : static_cast<uint32_t>(i) + (k <= s ? v[k - 1] : 0u));
    x_[ip] += r1, x_[iq] += r2, x_[i] = r2;
  }
  for (size_t k = m; k < m + n; ++k, advance()) {
    const uint32_t r3 = 1566083941u * mix(x_[i] + x_[ip] + x_[im]);
    const uint32_t r4 = r3 - static_cast<uint32_t>(i);
    x_[ip] ^= r3, x_[iq] ^= r4, x_[i] = r4;
  }
  // [rand.eng.mersenne]: a state that is zero but for x_0's low r bits becomes 2^(w-1).
  bool zero = (x_[0] & kUpper) == 0;
  for (size_t k = 1; k < n && zero; ++k) zero = x_[k] == 0;
  if (zero) x_[0] = kUpper;
}

void Mt19937Rounds::next(uint32_t* out) {
  // The recurrence in place: the first n - m words read words not yet replaced,
  // the rest read replaced ones n - m behind, so each loop vectorises.
  for (size_t i = 0; i < kN - kM; ++i) x_[i] = Twist(x_[i], x_[i + 1], x_[i + kM]);
  for (size_t i = kN - kM; i < kN - 1; ++i) x_[i] = Twist(x_[i], x_[i + 1], x_[i + kM - kN]);
  x_[kN - 1] = Twist(x_[kN - 1], x_[0], x_[kM - 1]);
  for (size_t i = 0; i < kN; ++i) {  // tempering
    uint32_t z = x_[i];
    z ^= z >> 11;
    z ^= (z << 7) & 0x9d2c5680u;
    z ^= (z << 15) & 0xefc60000u;
    out[i] = z ^ (z >> 18);
  }
}

void DrawNormal(Mt19937Rounds* rng, float sigma, float* out, size_t n) {
  constexpr size_t kRound = Mt19937Rounds::kRound, kPairs = kRound / 2;  // a round is whole attempts
  uint32_t r[kRound];
  float w[kRound], x[kPairs], y[kPairs], r2[kPairs], mult[kPairs];
  size_t done = 0;
  while (done < n) {
    rng->next(r);
    // Every attempt of the round at once: x, y uniform in [-1, 1), accepted inside the unit circle.
    for (size_t i = 0; i < kRound; ++i) w[i] = 2.0f * Canonical(r[i]) - 1.0f;
    size_t accepted = 0;
    for (size_t j = 0; j < kPairs; ++j) {
      const float xj = w[2 * j], yj = w[2 * j + 1], rj = xj * xj + yj * yj;
      x[accepted] = xj, y[accepted] = yj, r2[accepted] = rj;
      accepted += static_cast<size_t>((rj <= 1.0f) & (rj != 0.0f));
    }
    const size_t use = std::min(accepted, (n - done + 1) / 2);
    for (size_t j = 0; j < use; ++j) mult[j] = std::log(r2[j]);
    for (size_t j = 0; j < use; ++j) mult[j] = std::sqrt(-2.0f * mult[j] / r2[j]);
    const size_t pairs = std::min(use, (n - done) / 2);
    for (size_t j = 0; j < pairs; ++j) {
      out[done + 2 * j] = y[j] * mult[j] * sigma + 0.0f;
      out[done + 2 * j + 1] = x[j] * mult[j] * sigma + 0.0f;
    }
    done += 2 * pairs;
    if (pairs < use) out[done++] = y[pairs] * mult[pairs] * sigma + 0.0f;  // n odd: the last value alone
  }
}

cv::Mat EncodeRgbFrame(const cv::Mat& linear_rgb, float sigma, unsigned seed, unsigned frame) {
  CV_Assert(linear_rgb.type() == CV_32FC3);
  static const EncodeFn encode = SACCADE_AVX2_FMA_OR(EncodeAvx2, EncodeBaseline);
  cv::Mat out(linear_rgb.rows, linear_rgb.cols, CV_8UC3);
  const size_t row_values = static_cast<size_t>(linear_rgb.cols) * 3;
  ParallelForChunks(static_cast<size_t>(linear_rgb.rows), 16, [&](size_t r0, size_t r1) {
    std::vector<float> noise(row_values);
    std::vector<uint8_t> rgb(row_values);
    for (size_t y = r0; y < r1; ++y) {
      Mt19937Rounds rng({seed ^ 0x9e3779b9u, frame, static_cast<uint32_t>(y)});
      DrawNormal(&rng, sigma, noise.data(), row_values);
      encode(linear_rgb.ptr<float>(static_cast<int>(y)), noise.data(), rgb.data(), row_values);
      uint8_t* o = out.ptr<uint8_t>(static_cast<int>(y));
      for (size_t i = 0; i < row_values; i += 3) o[i] = rgb[i + 2], o[i + 1] = rgb[i + 1], o[i + 2] = rgb[i];
    }
  });
  return out;
}

namespace detail {
bool GammaPowerFast(const float* a, float* p, size_t n) {
#if SACCADE_X86_DISPATCH
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    GammaPowerAvx2(a, p, n);
    return true;
  }
#endif
  (void)a, (void)p, (void)n;
  return false;
}

cv::Mat EncodeRgbFrameWithStd(const cv::Mat& linear_rgb, float sigma, unsigned seed, unsigned frame) {
  CV_Assert(linear_rgb.type() == CV_32FC3);
  cv::Mat out(linear_rgb.rows, linear_rgb.cols, CV_8UC3);
  for (int y = 0; y < linear_rgb.rows; ++y) {
    std::seed_seq seq{seed ^ 0x9e3779b9u, frame, static_cast<unsigned>(y)};
    std::mt19937 rng(seq);
    std::normal_distribution<float> noise(0.0f, sigma);
    const cv::Vec3f* a = linear_rgb.ptr<cv::Vec3f>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < linear_rgb.cols; ++x)
      for (int c = 0; c < 3; ++c) {
        const float n = noise(rng);
        o[x][2 - c] = EncodeExact(a[x][c], n);
      }
  }
  return out;
}
}  // namespace detail

}  // namespace saccade::sim
