#include "engine/sim/sensor_noise.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "engine/core/cpu_dispatch.h"
#include "engine/core/parallel.h"

#if SACCADE_X86_DISPATCH
#include <immintrin.h>
#endif

// This file is compiled with -ffp-contract=off: the scalar and the vector noise
// round one operation at a time, alike. -fno-math-errno and -fno-trapping-math let
// the loops vectorise and change no value.

namespace saccade::sim {

namespace {

// The noise is counter-based: value i of a row is a function of the row's key and i
// alone, so a row's values are computed eight pairs at a time with no state between
// them. Value i's 32 random bits are H(i) = Mix(Mix(key.a + i * kWeyl) ^ key.b),
// with Mix the 32-bit finaliser of Appleby's MurmurHash3; a pair (2j, 2j + 1) makes two
// normal values by the Box-Muller transform (Box and Muller 1958):
//   u = ((H(2j) >> 8) + 1) / 2^24 in (0, 1],  r = sqrt(-2 ln u),
//   theta = q pi/2 + phi,  q the top 2 bits of H(2j + 1), phi uniform in (-pi/4, pi/4)
//   from its next 23 bits (uniform on the circle: a quadrant, and an angle within it),
//   values 2j and 2j + 1 = sigma r cos theta, sigma r sin theta.
// ln, sin and cos are polynomials (below); the scalar and the vector code do the same
// float operations in the same order, so they agree to the bit.
constexpr uint32_t kWeyl = 0x9e3779b9u;

inline uint32_t Mix(uint32_t h) {
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  return h ^ (h >> 16);
}

inline uint32_t Bits(NoiseKey key, uint32_t i) { return Mix(Mix(key.a + i * kWeyl) ^ key.b); }

// ln m = 2 atanh s, s = (m - 1) / (m + 1), for m in [1/sqrt 2, sqrt 2): |s| < 0.172, so
// the series to s^9 is exact to 1e-9; then ln u = e ln 2 + ln m.
constexpr float kSqrt2 = 1.41421356f, kLn2f = 0.693147181f;
constexpr float kAtanh[5] = {2.0f, 2.0f / 3.0f, 2.0f / 5.0f, 2.0f / 7.0f, 2.0f / 9.0f};
// sin and cos of |phi| <= pi/4 by their Taylor series to phi^7 and phi^8 (remainders
// below 3.2e-7 and 2.5e-8).
constexpr float kSin[4] = {1.0f, -1.0f / 6.0f, 1.0f / 120.0f, -1.0f / 5040.0f};
constexpr float kCos[5] = {1.0f, -1.0f / 2.0f, 1.0f / 24.0f, -1.0f / 720.0f, 1.0f / 40320.0f};
// phi = (t - (2^22 - 1/2)) * pi / 2^24 for the 23-bit t: the difference is exact.
constexpr float kPhiCentre = 4194303.5f,
                kPhiScale = static_cast<float>(3.14159265358979323846 / 16777216.0);

inline float FloatOf(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}
inline uint32_t BitsOf(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

// Values 2j and 2j + 1 of the row (before sigma).
inline void NormalPair(NoiseKey key, uint32_t j, float* z0, float* z1) {
  const uint32_t h1 = Bits(key, 2 * j), h2 = Bits(key, 2 * j + 1);
  // -2 ln u
  const float u = static_cast<float>(static_cast<int32_t>((h1 >> 8) + 1)) * 0x1p-24f;
  const uint32_t ub = BitsOf(u);
  int32_t e = static_cast<int32_t>(ub >> 23) - 127;
  float m = FloatOf((ub & 0x007fffffu) | 0x3f800000u);
  if (m > kSqrt2) m = m * 0.5f, e += 1;
  const float sm = (m - 1.0f) / (m + 1.0f), s2 = sm * sm;
  const float atanh =
      (((kAtanh[4] * s2 + kAtanh[3]) * s2 + kAtanh[2]) * s2 + kAtanh[1]) * s2 + kAtanh[0];
  const float ln_u = static_cast<float>(e) * kLn2f + atanh * sm;
  const float r = std::sqrt(-2.0f * ln_u);
  // cos and sin of theta
  const float phi =
      (static_cast<float>(static_cast<int32_t>((h2 >> 7) & 0x007fffffu)) - kPhiCentre) * kPhiScale;
  const float p2 = phi * phi;
  const float sn = (((kSin[3] * p2 + kSin[2]) * p2 + kSin[1]) * p2 + kSin[0]) * phi;
  const float cs = (((kCos[4] * p2 + kCos[3]) * p2 + kCos[2]) * p2 + kCos[1]) * p2 + kCos[0];
  const uint32_t q = h2 >> 30;  // (cos, sin) turned by q quarter turns
  const float x = (q & 1u) ? sn : cs, y = (q & 1u) ? cs : sn;
  *z0 = r * (((q ^ (q >> 1)) & 1u) ? -x : x);
  *z1 = r * ((q >> 1) ? -y : y);
}

// Values 2 first_pair ... 2 first_pair + n - 1 (sigma r cos theta + 0, which is +0 for -0).
void DrawNormalFrom(NoiseKey key, float sigma, uint32_t first_pair, float* out, size_t n) {
  for (size_t i = 0; i < n; i += 2) {
    float z0, z1;
    NormalPair(key, first_pair + static_cast<uint32_t>(i / 2), &z0, &z1);
    out[i] = z0 * sigma + 0.0f;
    if (i + 1 < n) out[i + 1] = z1 * sigma + 0.0f;
  }
}

#if SACCADE_X86_DISPATCH
__attribute__((target("avx2"), always_inline)) inline __m256i Mix8(__m256i h) {
  h = _mm256_xor_si256(h, _mm256_srli_epi32(h, 16));
  h = _mm256_mullo_epi32(h, _mm256_set1_epi32(static_cast<int32_t>(0x85ebca6bu)));
  h = _mm256_xor_si256(h, _mm256_srli_epi32(h, 13));
  h = _mm256_mullo_epi32(h, _mm256_set1_epi32(static_cast<int32_t>(0xc2b2ae35u)));
  return _mm256_xor_si256(h, _mm256_srli_epi32(h, 16));
}

__attribute__((target("avx2"), always_inline)) inline __m256 Splat(float v) {
  return _mm256_set1_ps(v);
}

// NormalPair for eight pairs at a time, the same operations as selects.
__attribute__((target("avx2"))) void DrawNormalAvx2(NoiseKey key, float sigma, float* out,
                                                    size_t n) {
  const __m256i ka = _mm256_set1_epi32(static_cast<int32_t>(key.a)),
                kb = _mm256_set1_epi32(static_cast<int32_t>(key.b));
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 one = _mm256_set1_ps(1.0f), sig = _mm256_set1_ps(sigma), zero = _mm256_setzero_ps();
  const __m256 sign = _mm256_set1_ps(-0.0f);
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m256i j = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int32_t>(i / 2)), lanes);
    const __m256i i1 = _mm256_add_epi32(j, j), i2 = _mm256_add_epi32(i1, _mm256_set1_epi32(1));
    const __m256i weyl = _mm256_set1_epi32(static_cast<int32_t>(kWeyl));
    const __m256i h1 =
        Mix8(_mm256_xor_si256(Mix8(_mm256_add_epi32(ka, _mm256_mullo_epi32(i1, weyl))), kb));
    const __m256i h2 =
        Mix8(_mm256_xor_si256(Mix8(_mm256_add_epi32(ka, _mm256_mullo_epi32(i2, weyl))), kb));
    const __m256 u = _mm256_mul_ps(
        _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_srli_epi32(h1, 8), _mm256_set1_epi32(1))),
        Splat(0x1p-24f));
    const __m256i ub = _mm256_castps_si256(u);
    __m256i e = _mm256_sub_epi32(_mm256_srli_epi32(ub, 23), _mm256_set1_epi32(127));
    __m256 m = _mm256_castsi256_ps(_mm256_or_si256(
        _mm256_and_si256(ub, _mm256_set1_epi32(0x007fffff)), _mm256_set1_epi32(0x3f800000)));
    const __m256 big = _mm256_cmp_ps(m, Splat(kSqrt2), _CMP_GT_OQ);
    m = _mm256_blendv_ps(m, _mm256_mul_ps(m, Splat(0.5f)), big);
    e = _mm256_sub_epi32(e, _mm256_castps_si256(big));  // the mask is -1 where halved
    const __m256 sm = _mm256_div_ps(_mm256_sub_ps(m, one), _mm256_add_ps(m, one)),
                 s2 = _mm256_mul_ps(sm, sm);
    __m256 at = _mm256_add_ps(_mm256_mul_ps(Splat(kAtanh[4]), s2), Splat(kAtanh[3]));
    at = _mm256_add_ps(_mm256_mul_ps(at, s2), Splat(kAtanh[2]));
    at = _mm256_add_ps(_mm256_mul_ps(at, s2), Splat(kAtanh[1]));
    at = _mm256_add_ps(_mm256_mul_ps(at, s2), Splat(kAtanh[0]));
    const __m256 ln_u =
        _mm256_add_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(e), Splat(kLn2f)), _mm256_mul_ps(at, sm));
    const __m256 r = _mm256_sqrt_ps(_mm256_mul_ps(Splat(-2.0f), ln_u));
    const __m256 phi =
        _mm256_mul_ps(_mm256_sub_ps(_mm256_cvtepi32_ps(_mm256_and_si256(
                                        _mm256_srli_epi32(h2, 7), _mm256_set1_epi32(0x007fffff))),
                                    Splat(kPhiCentre)),
                      Splat(kPhiScale));
    const __m256 p2 = _mm256_mul_ps(phi, phi);
    __m256 sn = _mm256_add_ps(_mm256_mul_ps(Splat(kSin[3]), p2), Splat(kSin[2]));
    sn = _mm256_add_ps(_mm256_mul_ps(sn, p2), Splat(kSin[1]));
    sn = _mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(sn, p2), Splat(kSin[0])), phi);
    __m256 cs = _mm256_add_ps(_mm256_mul_ps(Splat(kCos[4]), p2), Splat(kCos[3]));
    cs = _mm256_add_ps(_mm256_mul_ps(cs, p2), Splat(kCos[2]));
    cs = _mm256_add_ps(_mm256_mul_ps(cs, p2), Splat(kCos[1]));
    cs = _mm256_add_ps(_mm256_mul_ps(cs, p2), Splat(kCos[0]));
    const __m256i q = _mm256_srli_epi32(h2, 30);
    const __m256 odd = _mm256_castsi256_ps(
        _mm256_cmpeq_epi32(_mm256_and_si256(q, _mm256_set1_epi32(1)), _mm256_set1_epi32(1)));
    const __m256 x = _mm256_blendv_ps(cs, sn, odd), y = _mm256_blendv_ps(sn, cs, odd);
    // Negation flips the sign bit, as the scalar code's unary minus does.
    const __m256i flip_x =
        _mm256_and_si256(_mm256_xor_si256(q, _mm256_srli_epi32(q, 1)), _mm256_set1_epi32(1));
    const __m256 nx =
        _mm256_and_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(flip_x, _mm256_set1_epi32(1))), sign);
    const __m256 ny =
        _mm256_and_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(q, _mm256_set1_epi32(1))), sign);
    const __m256 z0 =
        _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(r, _mm256_xor_ps(x, nx)), sig), zero);
    const __m256 z1 =
        _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(r, _mm256_xor_ps(y, ny)), sig), zero);
    // Interleave: pairs 0-3 then 4-7.
    const __m256 lo = _mm256_unpacklo_ps(z0, z1), hi = _mm256_unpackhi_ps(z0, z1);
    _mm256_storeu_ps(out + i, _mm256_permute2f128_ps(lo, hi, 0x20));
    _mm256_storeu_ps(out + i + 8, _mm256_permute2f128_ps(lo, hi, 0x31));
  }
  DrawNormalFrom(key, sigma, static_cast<uint32_t>(i / 2), out + i, n - i);
}

SACCADE_AVX512_CODE_BEGIN

SACCADE_AVX512_TARGET inline __m512 Splat16(float v) { return _mm512_set1_ps(v); }

SACCADE_AVX512_TARGET inline __m512i Mix16(__m512i h) {
  h = _mm512_xor_si512(h, _mm512_srli_epi32(h, 16));
  h = _mm512_mullo_epi32(h, _mm512_set1_epi32(static_cast<int32_t>(0x85ebca6bu)));
  h = _mm512_xor_si512(h, _mm512_srli_epi32(h, 13));
  h = _mm512_mullo_epi32(h, _mm512_set1_epi32(static_cast<int32_t>(0xc2b2ae35u)));
  return _mm512_xor_si512(h, _mm512_srli_epi32(h, 16));
}

// DrawNormalAvx2 for sixteen pairs at a time, with masks for its selects (an image row's
// values are a multiple of 32 where its width is of 32 / 3; the rest one pair at a time).
SACCADE_AVX512_TARGET void DrawNormalAvx512(NoiseKey key, float sigma, float* out, size_t n) {
  const __m512i ka = _mm512_set1_epi32(static_cast<int32_t>(key.a)),
                kb = _mm512_set1_epi32(static_cast<int32_t>(key.b));
  const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512 one = _mm512_set1_ps(1.0f), sig = _mm512_set1_ps(sigma), zero = _mm512_setzero_ps();
  const __m512i sign = _mm512_set1_epi32(static_cast<int32_t>(0x80000000u));
  const __m512i weyl = _mm512_set1_epi32(static_cast<int32_t>(kWeyl));
  // Where the 32 values' pairs go: value 2j and 2j + 1 from lane j of z0 and z1.
  const __m512i even = _mm512_setr_epi32(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
  const __m512i odd =
      _mm512_setr_epi32(8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31);
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    const __m512i j = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int32_t>(i / 2)), lanes);
    const __m512i i1 = _mm512_add_epi32(j, j), i2 = _mm512_add_epi32(i1, _mm512_set1_epi32(1));
    const __m512i h1 =
        Mix16(_mm512_xor_si512(Mix16(_mm512_add_epi32(ka, _mm512_mullo_epi32(i1, weyl))), kb));
    const __m512i h2 =
        Mix16(_mm512_xor_si512(Mix16(_mm512_add_epi32(ka, _mm512_mullo_epi32(i2, weyl))), kb));
    const __m512 u = _mm512_mul_ps(
        _mm512_cvtepi32_ps(_mm512_add_epi32(_mm512_srli_epi32(h1, 8), _mm512_set1_epi32(1))),
        Splat16(0x1p-24f));
    const __m512i ub = _mm512_castps_si512(u);
    __m512i e = _mm512_sub_epi32(_mm512_srli_epi32(ub, 23), _mm512_set1_epi32(127));
    __m512 m = _mm512_castsi512_ps(_mm512_or_si512(
        _mm512_and_si512(ub, _mm512_set1_epi32(0x007fffff)), _mm512_set1_epi32(0x3f800000)));
    const __mmask16 big = _mm512_cmp_ps_mask(m, Splat16(kSqrt2), _CMP_GT_OQ);
    m = _mm512_mask_mul_ps(m, big, m, Splat16(0.5f));
    e = _mm512_mask_add_epi32(e, big, e, _mm512_set1_epi32(1));
    const __m512 sm = _mm512_div_ps(_mm512_sub_ps(m, one), _mm512_add_ps(m, one)),
                 s2 = _mm512_mul_ps(sm, sm);
    __m512 at = _mm512_add_ps(_mm512_mul_ps(Splat16(kAtanh[4]), s2), Splat16(kAtanh[3]));
    at = _mm512_add_ps(_mm512_mul_ps(at, s2), Splat16(kAtanh[2]));
    at = _mm512_add_ps(_mm512_mul_ps(at, s2), Splat16(kAtanh[1]));
    at = _mm512_add_ps(_mm512_mul_ps(at, s2), Splat16(kAtanh[0]));
    const __m512 ln_u =
        _mm512_add_ps(_mm512_mul_ps(_mm512_cvtepi32_ps(e), Splat16(kLn2f)), _mm512_mul_ps(at, sm));
    const __m512 r = _mm512_sqrt_ps(_mm512_mul_ps(Splat16(-2.0f), ln_u));
    const __m512 phi =
        _mm512_mul_ps(_mm512_sub_ps(_mm512_cvtepi32_ps(_mm512_and_si512(
                                        _mm512_srli_epi32(h2, 7), _mm512_set1_epi32(0x007fffff))),
                                    Splat16(kPhiCentre)),
                      Splat16(kPhiScale));
    const __m512 p2 = _mm512_mul_ps(phi, phi);
    __m512 sn = _mm512_add_ps(_mm512_mul_ps(Splat16(kSin[3]), p2), Splat16(kSin[2]));
    sn = _mm512_add_ps(_mm512_mul_ps(sn, p2), Splat16(kSin[1]));
    sn = _mm512_mul_ps(_mm512_add_ps(_mm512_mul_ps(sn, p2), Splat16(kSin[0])), phi);
    __m512 cs = _mm512_add_ps(_mm512_mul_ps(Splat16(kCos[4]), p2), Splat16(kCos[3]));
    cs = _mm512_add_ps(_mm512_mul_ps(cs, p2), Splat16(kCos[2]));
    cs = _mm512_add_ps(_mm512_mul_ps(cs, p2), Splat16(kCos[1]));
    cs = _mm512_add_ps(_mm512_mul_ps(cs, p2), Splat16(kCos[0]));
    const __m512i q = _mm512_srli_epi32(h2, 30);
    const __mmask16 q_odd = _mm512_test_epi32_mask(q, _mm512_set1_epi32(1));
    const __m512 x = _mm512_mask_blend_ps(q_odd, cs, sn), y = _mm512_mask_blend_ps(q_odd, sn, cs);
    // Negation flips the sign bit, as the scalar code's unary minus does.
    const __mmask16 flip_x =
        _mm512_test_epi32_mask(_mm512_xor_si512(q, _mm512_srli_epi32(q, 1)), _mm512_set1_epi32(1));
    const __mmask16 flip_y = _mm512_cmpgt_epi32_mask(q, _mm512_set1_epi32(1));
    const __m512 nx = _mm512_castsi512_ps(_mm512_maskz_mov_epi32(flip_x, sign));
    const __m512 ny = _mm512_castsi512_ps(_mm512_maskz_mov_epi32(flip_y, sign));
    const __m512 z0 =
        _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(r, _mm512_xor_ps(x, nx)), sig), zero);
    const __m512 z1 =
        _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(r, _mm512_xor_ps(y, ny)), sig), zero);
    _mm512_storeu_ps(out + i, _mm512_permutex2var_ps(z0, even, z1));
    _mm512_storeu_ps(out + i + 16, _mm512_permutex2var_ps(z0, odd, z1));
  }
  DrawNormalFrom(key, sigma, static_cast<uint32_t>(i / 2), out + i, n - i);
}
SACCADE_AVX512_CODE_END
#endif

// The exact value, as the frame was first defined.
inline uint8_t EncodeExact(float linear, float noise) {
  return cv::saturate_cast<uint8_t>(255.0f * std::pow(std::clamp(linear, 0.0f, 1.0f), 1.0f / 2.2f) + noise);
}

void EncodeBaseline(const float* linear, const float* noise, uint8_t* out, size_t n) {
  for (size_t i = 0; i < n; ++i) out[i] = EncodeExact(linear[i], noise[i]);
}

#if SACCADE_X86_DISPATCH
// The fast gamma's two series, highest power first: log2 m = (2 / ln 2) * (s + s^3/3 + ...
// + s^9/9) in s^2 (times s), and 2^f = sum (f ln 2)^j / j!, j <= 7, in f.
constexpr float k2Ln2 = 2.8853900817779268f;  // 2 / ln 2
constexpr float kLog2Series[5] = {k2Ln2 / 9.0f, k2Ln2 / 7.0f, k2Ln2 / 5.0f, k2Ln2 / 3.0f, k2Ln2};
constexpr double kLn2d = 0.69314718055994531;
constexpr float kExp2Series[8] = {
    static_cast<float>(kLn2d * kLn2d * kLn2d * kLn2d * kLn2d * kLn2d * kLn2d / 5040.0),
    static_cast<float>(kLn2d* kLn2d* kLn2d* kLn2d* kLn2d* kLn2d / 720.0),
    static_cast<float>(kLn2d* kLn2d* kLn2d* kLn2d* kLn2d / 120.0),
    static_cast<float>(kLn2d* kLn2d* kLn2d* kLn2d / 24.0),
    static_cast<float>(kLn2d* kLn2d* kLn2d / 6.0),
    static_cast<float>(kLn2d* kLn2d / 2.0),
    static_cast<float>(kLn2d),
    1.0f};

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
  __m256 poly = _mm256_set1_ps(kLog2Series[0]);
  for (int j = 1; j < 5; ++j) poly = _mm256_fmadd_ps(poly, s2, _mm256_set1_ps(kLog2Series[j]));
  const __m256 log2m = _mm256_mul_ps(poly, s);
  const __m256 gamma = _mm256_set1_ps(1.0f / 2.2f);
  const __m256 y = _mm256_fmadd_ps(gamma, log2m, _mm256_mul_ps(gamma, _mm256_cvtepi32_ps(e)));
  const __m256 k = _mm256_round_ps(y, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m256 f = _mm256_sub_ps(y, k);
  // 2^f = sum (f ln 2)^j / j!, j <= 7; the remainder is below 5e-9 for |f| <= 1/2.
  __m256 ex = _mm256_set1_ps(kExp2Series[0]);
  for (int j = 1; j < 8; ++j) ex = _mm256_fmadd_ps(ex, f, _mm256_set1_ps(kExp2Series[j]));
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

SACCADE_AVX512_CODE_BEGIN
// PowGammaAvx2 on sixteen values: the same fused operations in the same order.
SACCADE_AVX512_TARGET inline __m512 PowGammaAvx512(__m512 a) {
  const __m512i bits = _mm512_castps_si512(a);
  __m512i e = _mm512_sub_epi32(_mm512_srli_epi32(bits, 23), _mm512_set1_epi32(127));
  __m512 m = _mm512_castsi512_ps(_mm512_or_si512(
      _mm512_and_si512(bits, _mm512_set1_epi32(0x007fffff)), _mm512_set1_epi32(0x3f800000)));
  const __mmask16 big = _mm512_cmp_ps_mask(m, _mm512_set1_ps(1.41421356f), _CMP_GT_OQ);
  m = _mm512_mask_mul_ps(m, big, m, _mm512_set1_ps(0.5f));
  e = _mm512_mask_add_epi32(e, big, e, _mm512_set1_epi32(1));
  const __m512 s =
      _mm512_div_ps(_mm512_sub_ps(m, _mm512_set1_ps(1.0f)), _mm512_add_ps(m, _mm512_set1_ps(1.0f)));
  const __m512 s2 = _mm512_mul_ps(s, s);
  __m512 poly = _mm512_set1_ps(kLog2Series[0]);
  for (int j = 1; j < 5; ++j) poly = _mm512_fmadd_ps(poly, s2, _mm512_set1_ps(kLog2Series[j]));
  const __m512 log2m = _mm512_mul_ps(poly, s);
  const __m512 gamma = _mm512_set1_ps(1.0f / 2.2f);
  const __m512 y = _mm512_fmadd_ps(gamma, log2m, _mm512_mul_ps(gamma, _mm512_cvtepi32_ps(e)));
  const __m512 k = _mm512_roundscale_ps(y, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m512 f = _mm512_sub_ps(y, k);
  __m512 ex = _mm512_set1_ps(kExp2Series[0]);
  for (int j = 1; j < 8; ++j) ex = _mm512_fmadd_ps(ex, f, _mm512_set1_ps(kExp2Series[j]));
  const __m512i scale =
      _mm512_slli_epi32(_mm512_add_epi32(_mm512_cvtps_epi32(k), _mm512_set1_epi32(127)), 23);
  return _mm512_mul_ps(ex, _mm512_castsi512_ps(scale));
}

// EncodeAvx2 on sixteen values a step; the last ones go to the AVX2 build.
SACCADE_AVX512_TARGET void EncodeAvx512(const float* linear, const float* noise, uint8_t* out,
                                        size_t n) {
  const __m512 tiny = _mm512_set1_ps(0x1p-40f), one = _mm512_set1_ps(1.0f),
               zero = _mm512_setzero_ps();
  const __m512 c255 = _mm512_set1_ps(255.0f), limit = _mm512_set1_ps(0.5f - kBoundaryMargin);
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m512 a = _mm512_loadu_ps(linear + i);
    const __mmask16 is_zero = _mm512_cmp_ps_mask(a, zero, _CMP_LE_OQ);
    const __mmask16 in_range = _mm512_cmp_ps_mask(a, tiny, _CMP_GE_OQ);  // false for NaN
    // min then max as the AVX2 build takes them (a NaN becomes 1; it is computed exactly below).
    const __m512 p =
        _mm512_maskz_mov_ps(static_cast<__mmask16>(~is_zero),
                            PowGammaAvx512(_mm512_max_ps(_mm512_min_ps(a, one), tiny)));
    const __m512 v = _mm512_fmadd_ps(c255, p, _mm512_loadu_ps(noise + i));
    const __m512 r = _mm512_roundscale_ps(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    const __mmask16 far = _mm512_cmp_ps_mask(_mm512_abs_ps(_mm512_sub_ps(v, r)), limit, _CMP_LT_OQ);
    const __mmask16 ok = far & (is_zero | in_range);
    // Rounded to nearest, then saturated to 0..255 as packs and packus do.
    const __m512i q = _mm512_cvtps_epi32(v);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                     _mm512_cvtusepi32_epi8(_mm512_max_epi32(q, _mm512_setzero_si512())));
    if (ok != 0xffff)
      for (int l = 0; l < 16; ++l)
        if (!(ok >> l & 1)) out[i + l] = EncodeExact(linear[i + l], noise[i + l]);
  }
  EncodeAvx2(linear + i, noise + i, out + i, n - i);
}
SACCADE_AVX512_CODE_END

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

NoiseKey RowNoiseKey(unsigned seed, unsigned frame, unsigned row) {
  const uint32_t a = Mix(Mix(Mix(seed ^ kWeyl) + frame) ^ row);
  return {a, Mix(a + kWeyl)};
}

void DrawNormal(NoiseKey key, float sigma, float* out, size_t n) {
  using DrawFn = void (*)(NoiseKey, float, float*, size_t);
  static const DrawFn draw = SACCADE_AVX512_OR(
      DrawNormalAvx512, SACCADE_AVX2_OR(DrawNormalAvx2, detail::DrawNormalScalar));
  draw(key, sigma, out, n);
}

void MeanOfSubframes(cv::Mat* sum, const cv::Mat& last, int n) {
  CV_Assert(n >= 2 && sum->type() == CV_32FC3 && last.type() == CV_32FC3 &&
            sum->size() == last.size());
  // The sum rounded to float as `+=` stores it, then OpenCV's scaling: times float(1 / n),
  // plus its zero offset (which makes a -0 +0).
  const float scale = static_cast<float>(1.0 / n);
  const size_t w = static_cast<size_t>(sum->cols) * 3;
  ParallelForChunks(static_cast<size_t>(sum->rows), 16, [&](size_t r0, size_t r1) {
    for (size_t y = r0; y < r1; ++y) {
      float* __restrict a = sum->ptr<float>(static_cast<int>(y));
      const float* __restrict b = last.ptr<float>(static_cast<int>(y));
      for (size_t i = 0; i < w; ++i) a[i] = (a[i] + b[i]) * scale + 0.0f;
    }
  });
}

cv::Mat EncodeRgbFrame(const cv::Mat& linear_rgb, float sigma, unsigned seed, unsigned frame) {
  CV_Assert(linear_rgb.type() == CV_32FC3);
  static const EncodeFn encode =
      SACCADE_AVX512_OR(EncodeAvx512, SACCADE_AVX2_FMA_OR(EncodeAvx2, EncodeBaseline));
  cv::Mat out(linear_rgb.rows, linear_rgb.cols, CV_8UC3);
  const size_t row_values = static_cast<size_t>(linear_rgb.cols) * 3;
  ParallelForChunks(static_cast<size_t>(linear_rgb.rows), 16, [&](size_t r0, size_t r1) {
    std::vector<float> noise(row_values);
    std::vector<uint8_t> rgb(row_values);
    for (size_t y = r0; y < r1; ++y) {
      DrawNormal(RowNoiseKey(seed, frame, static_cast<unsigned>(y)), sigma, noise.data(),
                 row_values);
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

void DrawNormalScalar(NoiseKey key, float sigma, float* out, size_t n) {
  DrawNormalFrom(key, sigma, 0, out, n);
}

cv::Mat EncodeRgbFrameExact(const cv::Mat& linear_rgb, float sigma, unsigned seed, unsigned frame) {
  CV_Assert(linear_rgb.type() == CV_32FC3);
  cv::Mat out(linear_rgb.rows, linear_rgb.cols, CV_8UC3);
  std::vector<float> noise(static_cast<size_t>(linear_rgb.cols) * 3);
  for (int y = 0; y < linear_rgb.rows; ++y) {
    DrawNormalScalar(RowNoiseKey(seed, frame, static_cast<unsigned>(y)), sigma, noise.data(),
                       noise.size());
    const cv::Vec3f* a = linear_rgb.ptr<cv::Vec3f>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < linear_rgb.cols; ++x)
      for (int c = 0; c < 3; ++c)
        o[x][2 - c] = EncodeExact(a[x][c], noise[3 * static_cast<size_t>(x) + c]);
  }
  return out;
}
}  // namespace detail

}  // namespace saccade::sim
