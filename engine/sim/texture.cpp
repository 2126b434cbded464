#include "engine/sim/texture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "engine/core/cpu_dispatch.h"
#include "engine/sim/scene.h"  // Luminance

#if SACCADE_X86_DISPATCH
#include <immintrin.h>
#endif

namespace saccade::sim {

void Texture::at_many(const double* u, const double* v, const double* fp, size_t n, double t, Rgb* out) const {
  for (size_t k = 0; k < n; ++k) out[k] = at(u[k], v[k], fp[k], t);
}

namespace {

// Integral from 0 to x of the indicator of the square wave of period 2 that is 1
// on [0, 1) and 0 on [1, 2): one unit per period plus the part of this period.
double SquareIntegral(double x) {
  const double periods = std::floor(x / 2.0);
  return periods + std::min(1.0, x - 2.0 * periods);
}

// Box-filtered square wave of period 2 over [x - w/2, x + w/2], in [-1, 1].
double FilteredSquare(double x, double w) {
  if (w < 1e-6) return (x - 2.0 * std::floor(x / 2.0)) < 1.0 ? 1.0 : -1.0;
  if (w >= 2.0) return 0.0;
  return (SquareIntegral(x + w / 2) - SquareIntegral(x - w / 2)) / w * 2.0 - 1.0;
}

// std::round (halves away from zero), inline: x - trunc(x) is exact, so this is
// the same value for every x, NaN and infinities included.
double RoundHalfAway(double x) {
  const double r = std::trunc(x);
  return std::abs(x - r) >= 0.5 ? r + std::copysign(1.0, x) : r;
}

// Box-filtered indicator of [a, b] at x with footprint w, in [0, 1].
double FilteredStep(double x, double a, double b, double w) {
  const double lo = std::max(a, x - w / 2), hi = std::min(b, x + w / 2);
  if (w < 1e-9) return (x >= a && x <= b) ? 1.0 : 0.0;
  return std::clamp((hi - lo) / w, 0.0, 1.0);
}

Rgb Mix(const Rgb& a, const Rgb& b, double t) { return a * static_cast<float>(1 - t) + b * static_cast<float>(t); }

// Band-limited value noise, written without branches, the form the AVX2 version
// below computes eight points at a time. A point's lattice coordinates are double
// (a cell's position to 2^-52 of the coordinate, wherever the point is); from the
// cell's corner on it is float: the offset in the cell, the smoothstep, the lattice
// (float) and the octave sum, which need no more. Octaves finer than two pixel
// footprints are left out: an octave is used while every coarser one was (the masks
// stand for a loop's break). Of the lattice hash ((i * 73856093) ^ (j * 19349663)) &
// 1023 only the low 10 bits count, so it is computed from the cell index modulo 1024,
// the low 10 bits of the index as a 32-bit integer (0 for cells past 2^31, where no
// scene reaches, and for what is not a number).
constexpr size_t kLattice = 1024;

// The textures' at_many work through blocks of this many points (stack buffers).
constexpr size_t kBlock = 256;

template <typename F>
void ForBlocks(size_t n, F&& f) {
  for (size_t k0 = 0; k0 < n; k0 += kBlock) f(k0, std::min(kBlock, n - k0));
}

// A block's colours, left uninitialised: Rgb's constructor zeroes, which cost as
// much as a short run's texturing when every call cleared its buffers.
struct RgbBlock {
  union {
    Rgb v[kBlock];
  };
  RgbBlock() {}
};

inline __attribute__((always_inline)) double Clamp01(double x) { return x < 0.0 ? 0.0 : (1.0 < x ? 1.0 : x); }

// The cell index floor(x) modulo 1024, as the vector version's truncation to int32
// (whose out-of-range value 0x80000000 has no low bits) and & 1023.
inline __attribute__((always_inline)) int32_t Cell1024(double fx) {
  const bool in_range = fx >= -2147483648.0 && fx < 2147483648.0;
  return (in_range ? static_cast<int32_t>(fx) : INT32_MIN) & 1023;
}

// The hash's factors modulo 1024.
constexpr int32_t kHashA = 73856093 & 1023, kHashB = 19349663 & 1023;

// The lattice values at the corners of cell (i, j), i and j modulo 1024. Cell i + 1's
// hash (i + 1) kA = i kA + kA, modulo 1024.
struct CellCorners {
  float l00, l10, l01, l11;
  CellCorners(const float* lattice, int32_t i, int32_t j) {
    const int32_t a0 = (i * kHashA) & 1023, a1 = (a0 + kHashA) & 1023;
    const int32_t b0 = (j * kHashB) & 1023, b1 = (b0 + kHashB) & 1023;
    l00 = lattice[a0 ^ b0], l10 = lattice[a1 ^ b0], l01 = lattice[a0 ^ b1], l11 = lattice[a1 ^ b1];
  }
};

inline __attribute__((always_inline)) float ValueNoise(const float* lattice, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const CellCorners c(lattice, Cell1024(fx), Cell1024(fy));
  const float l00 = c.l00, l10 = c.l10, l01 = c.l01, l11 = c.l11;
  float tx = static_cast<float>(x - fx), ty = static_cast<float>(y - fy);
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const float a = l00 + (l10 - l00) * tx;
  const float b = l01 + (l11 - l01) * tx;
  return a + (b - a) * ty;
}

// The normalised octave sum at n points (NoiseTex::at, the build without AVX2,
// and the last points of a run). u / s for s = scale / 2^o is u * (1 / scale) * 2^o.
inline __attribute__((always_inline)) void NoiseManyBody(const float* lattice, double scale, const double* u,
                                                         const double* v, const double* fp, size_t n, double* out) {
  const double inv = 1.0 / scale;
  const float sc = static_cast<float>(scale);
  for (size_t k = 0; k < n; ++k) {
    float sum = 0, amp = 1, norm = 0, s = sc;
    double pow2 = 1;
    bool on = true;
    const float fp2 = 2.0f * static_cast<float>(fp[k]);
    const double su = u[k] * inv, sv = v[k] * inv;
#pragma GCC unroll 3
    for (int o = 0; o < 3; ++o) {
      const float f = (s - fp2) / (fp2 + 1e-12f);
      const float fade = f < 0.0f ? 0.0f : (1.0f < f ? 1.0f : f);
      on = on & !(fade <= 0.0f);
      const float val = ValueNoise(lattice, su * pow2 + 17.3 * o, sv * pow2 - 9.1 * o);
      // Computed unconditionally, then selected. A finer octave's share of the
      // normalisation fades in with it (fully from a quarter of its fade): counted
      // whole from its first trace on, it made the mean jump where it faded out,
      // a step of a row of pixels across the road at one instant.
      const float weight = o == 0 ? 1.0f : std::min(1.0f, 4.0f * fade);
      const float sum_on = sum + amp * fade * val, norm_on = norm + amp * weight;
      sum = on ? sum_on : sum;
      norm = on ? norm_on : norm;
      amp *= 0.55f;
      s *= 0.5f;
      pow2 *= 2.0;
    }
    out[k] = norm > 0.0f ? static_cast<double>(sum / norm) : 0.0;
  }
}

using NoiseManyFn = void (*)(const float*, double, const double*, const double*, const double*, size_t, double*);

void NoiseManyBaseline(const float* lattice, double scale, const double* u, const double* v, const double* fp,
                       size_t n, double* out) {
  NoiseManyBody(lattice, scale, u, v, fp, n, out);
}

// FilteredStep(u, u0, u1, fp) * FilteredStep(v, v0, v1, fp) at n points, rect = {u0, v0, u1, v1}.
using RectMaskManyFn = void (*)(const double*, const double*, const double*, size_t, const double*, double*);

double RectMask(double u, double v, double fp, const double* rect) {
  return FilteredStep(u, rect[0], rect[2], fp) * FilteredStep(v, rect[1], rect[3], fp);
}

void RectMaskManyBaseline(const double* u, const double* v, const double* fp, size_t n, const double* rect,
                          double* out) {
  for (size_t k = 0; k < n; ++k) out[k] = RectMask(u[k], v[k], fp[k], rect);
}

// Road markings' mask: across * along of RoadTex::Markings, at n points.
using MarkingMaskManyFn = void (*)(const double*, const double*, const double*, size_t, double, double*);

void MarkingMaskManyBaseline(const double* u, const double* v, const double* fp, size_t n, double lane,
                             double* out) {
  for (size_t k = 0; k < n; ++k) {
    const double line = RoundHalfAway(u[k] / lane) * lane;
    const double across = FilteredStep(u[k], line - 0.075, line + 0.075, fp[k]);
    const double vv = v[k] - 9.0 * std::floor(v[k] / 9.0);
    out[k] = across * FilteredStep(vv, 0.0, 3.0, fp[k]);
  }
}

// The checker's product of filtered square waves (+1 on `a` cells), at n points.
using CheckerManyFn = void (*)(const double*, const double*, const double*, size_t, double, double*);

void CheckerManyBaseline(const double* u, const double* v, const double* fp, size_t n, double cell, double* out) {
  for (size_t k = 0; k < n; ++k) {
    const double w = fp[k] / cell;
    out[k] = FilteredSquare(u[k] / cell, w) * FilteredSquare(v[k] / cell, w);
  }
}

#if SACCADE_X86_DISPATCH
// Four points at a time with AVX2, eight for the value noise (the compiler does
// not vectorise the loops above): the same operations in the same order, without
// FMA, which would round differently from at(). Selects replace the branches; the
// lattice is gathered.
#define SACCADE_AVX2 __attribute__((target("avx2"), always_inline)) inline

SACCADE_AVX2 __m256d Select(__m256d mask, __m256d yes, __m256d no) { return _mm256_blendv_pd(no, yes, mask); }

// Eight doubles as floats, and the float select.
SACCADE_AVX2 __m256 Load8(const double* p) {
  return _mm256_set_m128(_mm256_cvtpd_ps(_mm256_loadu_pd(p + 4)),
                         _mm256_cvtpd_ps(_mm256_loadu_pd(p)));
}
SACCADE_AVX2 __m256 Sel8(__m256 mask, __m256 yes, __m256 no) {
  return _mm256_blendv_ps(no, yes, mask);
}

// Cell1024 of eight coordinates (two halves of four), and their offsets in the cell as floats.
SACCADE_AVX2 void Cells8(__m256d lo, __m256d hi, __m256i* cell, __m256* offset) {
  const __m256d flo = _mm256_floor_pd(lo), fhi = _mm256_floor_pd(hi);
  *cell = _mm256_and_si256(_mm256_set_m128i(_mm256_cvttpd_epi32(fhi), _mm256_cvttpd_epi32(flo)),
                           _mm256_set1_epi32(1023));
  *offset = _mm256_set_m128(_mm256_cvtpd_ps(_mm256_sub_pd(hi, fhi)),
                            _mm256_cvtpd_ps(_mm256_sub_pd(lo, flo)));
}

// ValueNoise of eight points.
SACCADE_AVX2 __m256 ValueNoise8(const float* lattice, __m256d xlo, __m256d xhi, __m256d ylo,
                                __m256d yhi) {
  __m256i i, j;
  __m256 tx, ty;
  Cells8(xlo, xhi, &i, &tx);
  Cells8(ylo, yhi, &j, &ty);
  __m256 l00, l10, l01, l11;
  // Eight neighbouring points mostly lie in one or two cells (nine times in ten in
  // forward-collision): then the first and the last point's corners are read and each
  // point takes its cell's, instead of gathering four times eight.
  const __m256i ij = _mm256_or_si256(i, _mm256_slli_epi32(j, 10));
  const __m256i first = _mm256_permutevar8x32_epi32(ij, _mm256_setzero_si256());
  const __m256i last = _mm256_permutevar8x32_epi32(ij, _mm256_set1_epi32(7));
  const __m256i is_first = _mm256_cmpeq_epi32(ij, first);
  if (_mm256_movemask_epi8(_mm256_or_si256(is_first, _mm256_cmpeq_epi32(ij, last))) == -1) {
    const CellCorners c0(lattice, _mm256_cvtsi256_si32(i), _mm256_cvtsi256_si32(j));
    const CellCorners c7(lattice, _mm256_extract_epi32(i, 7), _mm256_extract_epi32(j, 7));
    const __m256 pick = _mm256_castsi256_ps(is_first);
    l00 = _mm256_blendv_ps(_mm256_set1_ps(c7.l00), _mm256_set1_ps(c0.l00), pick);
    l10 = _mm256_blendv_ps(_mm256_set1_ps(c7.l10), _mm256_set1_ps(c0.l10), pick);
    l01 = _mm256_blendv_ps(_mm256_set1_ps(c7.l01), _mm256_set1_ps(c0.l01), pick);
    l11 = _mm256_blendv_ps(_mm256_set1_ps(c7.l11), _mm256_set1_ps(c0.l11), pick);
  } else {
    const __m256i mask = _mm256_set1_epi32(1023);
    const __m256i a0 = _mm256_and_si256(_mm256_mullo_epi32(i, _mm256_set1_epi32(kHashA)), mask);
    const __m256i a1 = _mm256_and_si256(_mm256_add_epi32(a0, _mm256_set1_epi32(kHashA)), mask);
    const __m256i b0 = _mm256_and_si256(_mm256_mullo_epi32(j, _mm256_set1_epi32(kHashB)), mask);
    const __m256i b1 = _mm256_and_si256(_mm256_add_epi32(b0, _mm256_set1_epi32(kHashB)), mask);
    l00 = _mm256_i32gather_ps(lattice, _mm256_xor_si256(a0, b0), 4);
    l10 = _mm256_i32gather_ps(lattice, _mm256_xor_si256(a1, b0), 4);
    l01 = _mm256_i32gather_ps(lattice, _mm256_xor_si256(a0, b1), 4);
    l11 = _mm256_i32gather_ps(lattice, _mm256_xor_si256(a1, b1), 4);
  }
  const __m256 three = _mm256_set1_ps(3.0f), two = _mm256_set1_ps(2.0f);
  tx = _mm256_mul_ps(_mm256_mul_ps(tx, tx), _mm256_sub_ps(three, _mm256_mul_ps(two, tx)));
  ty = _mm256_mul_ps(_mm256_mul_ps(ty, ty), _mm256_sub_ps(three, _mm256_mul_ps(two, ty)));
  const __m256 a = _mm256_add_ps(l00, _mm256_mul_ps(_mm256_sub_ps(l10, l00), tx));
  const __m256 b = _mm256_add_ps(l01, _mm256_mul_ps(_mm256_sub_ps(l11, l01), tx));
  return _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), ty));
}

__attribute__((target("avx2"))) void NoiseManyAvx2(const float* lattice, double scale, const double* u,
                                                   const double* v, const double* fp, size_t n, double* out) {
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const __m256d inv = _mm256_set1_pd(1.0 / scale);
  const float sc = static_cast<float>(scale);
  size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256 fp2 = _mm256_mul_ps(_mm256_set1_ps(2.0f), Load8(fp + k));
    const __m256 den = _mm256_add_ps(fp2, _mm256_set1_ps(1e-12f));
    const __m256d su_lo = _mm256_mul_pd(_mm256_loadu_pd(u + k), inv),
                  su_hi = _mm256_mul_pd(_mm256_loadu_pd(u + k + 4), inv);
    const __m256d sv_lo = _mm256_mul_pd(_mm256_loadu_pd(v + k), inv),
                  sv_hi = _mm256_mul_pd(_mm256_loadu_pd(v + k + 4), inv);
    __m256 sum = zero, norm = zero, on = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    float amp = 1, s = sc;
    double pow2 = 1;
    for (int o = 0; o < 3; ++o) {
      const __m256 f = _mm256_div_ps(_mm256_sub_ps(_mm256_set1_ps(s), fp2), den);
      // f < 0 ? 0 : (1 < f ? 1 : f)
      const __m256 fade = Sel8(_mm256_cmp_ps(f, zero, _CMP_LT_OQ), zero,
                               Sel8(_mm256_cmp_ps(one, f, _CMP_LT_OQ), one, f));
      on = _mm256_and_ps(on, _mm256_cmp_ps(fade, zero, _CMP_NLE_UQ));  // !(fade <= 0)
      if (_mm256_testz_ps(on, on)) break;  // no point uses this octave or a finer one
      const __m256d p4 = _mm256_set1_pd(pow2), ox = _mm256_set1_pd(17.3 * o),
                    oy = _mm256_set1_pd(9.1 * o);
      const __m256 val = ValueNoise8(lattice, _mm256_add_pd(_mm256_mul_pd(su_lo, p4), ox),
                                     _mm256_add_pd(_mm256_mul_pd(su_hi, p4), ox),
                                     _mm256_sub_pd(_mm256_mul_pd(sv_lo, p4), oy),
                                     _mm256_sub_pd(_mm256_mul_pd(sv_hi, p4), oy));
      sum =
          Sel8(on, _mm256_add_ps(sum, _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(amp), fade), val)),
               sum);
      const __m256 weight =
          o == 0 ? one : _mm256_min_ps(_mm256_mul_ps(_mm256_set1_ps(4.0f), fade), one);
      norm = Sel8(on, _mm256_add_ps(norm, _mm256_mul_ps(_mm256_set1_ps(amp), weight)), norm);
      amp *= 0.55f;
      s *= 0.5f;
      pow2 *= 2.0;
    }
    const __m256 positive = _mm256_cmp_ps(norm, zero, _CMP_GT_OQ);
    const __m256 mean = Sel8(positive, _mm256_div_ps(sum, Sel8(positive, norm, one)), zero);
    _mm256_storeu_pd(out + k, _mm256_cvtps_pd(_mm256_castps256_ps128(mean)));
    _mm256_storeu_pd(out + k + 4, _mm256_cvtps_pd(_mm256_extractf128_ps(mean, 1)));
  }
  NoiseManyBody(lattice, scale, u + k, v + k, fp + k, n - k, out + k);
}

SACCADE_AVX512_CODE_BEGIN
// NoiseManyAvx2's operations sixteen points at a time with 512-bit vectors (full width
// on recent cores), masks for selects; the last points go to the AVX2 build. The file is
// compiled with -ffp-contract=off, so a * b + c rounds twice here too.
SACCADE_AVX512_TARGET inline __m512 Load16(const double* p) {
  return _mm512_insertf32x8(_mm512_castps256_ps512(_mm512_cvtpd_ps(_mm512_loadu_pd(p))),
                            _mm512_cvtpd_ps(_mm512_loadu_pd(p + 8)), 1);
}

// Cells8 for sixteen coordinates.
SACCADE_AVX512_TARGET inline void Cells16(__m512d lo, __m512d hi, __m512i* cell, __m512* offset) {
  const __m512d flo = _mm512_roundscale_pd(lo, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  const __m512d fhi = _mm512_roundscale_pd(hi, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  *cell = _mm512_and_si512(_mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvttpd_epi32(flo)),
                                              _mm512_cvttpd_epi32(fhi), 1),
                           _mm512_set1_epi32(1023));
  *offset = _mm512_insertf32x8(_mm512_castps256_ps512(_mm512_cvtpd_ps(_mm512_sub_pd(lo, flo))),
                               _mm512_cvtpd_ps(_mm512_sub_pd(hi, fhi)), 1);
}

SACCADE_AVX512_TARGET inline __m512 ValueNoise16(const float* lattice, __m512d xlo, __m512d xhi,
                                                 __m512d ylo, __m512d yhi) {
  __m512i i, j;
  __m512 tx, ty;
  Cells16(xlo, xhi, &i, &tx);
  Cells16(ylo, yhi, &j, &ty);
  __m512 l00, l10, l01, l11;
  const __m512i ij = _mm512_or_si512(i, _mm512_slli_epi32(j, 10));
  const __mmask16 is_first =
      _mm512_cmpeq_epi32_mask(ij, _mm512_permutexvar_epi32(_mm512_setzero_si512(), ij));
  const __mmask16 is_last =
      _mm512_cmpeq_epi32_mask(ij, _mm512_permutexvar_epi32(_mm512_set1_epi32(15), ij));
  if (static_cast<__mmask16>(is_first | is_last) == 0xffff) {
    const __m128i i3 = _mm512_extracti32x4_epi32(i, 3), j3 = _mm512_extracti32x4_epi32(j, 3);
    const CellCorners c0(lattice, _mm512_cvtsi512_si32(i), _mm512_cvtsi512_si32(j));
    const CellCorners c15(lattice, _mm_extract_epi32(i3, 3), _mm_extract_epi32(j3, 3));
    l00 = _mm512_mask_blend_ps(is_first, _mm512_set1_ps(c15.l00), _mm512_set1_ps(c0.l00));
    l10 = _mm512_mask_blend_ps(is_first, _mm512_set1_ps(c15.l10), _mm512_set1_ps(c0.l10));
    l01 = _mm512_mask_blend_ps(is_first, _mm512_set1_ps(c15.l01), _mm512_set1_ps(c0.l01));
    l11 = _mm512_mask_blend_ps(is_first, _mm512_set1_ps(c15.l11), _mm512_set1_ps(c0.l11));
  } else {
    const __m512i mask = _mm512_set1_epi32(1023);
    const __m512i a0 = _mm512_and_si512(_mm512_mullo_epi32(i, _mm512_set1_epi32(kHashA)), mask);
    const __m512i a1 = _mm512_and_si512(_mm512_add_epi32(a0, _mm512_set1_epi32(kHashA)), mask);
    const __m512i b0 = _mm512_and_si512(_mm512_mullo_epi32(j, _mm512_set1_epi32(kHashB)), mask);
    const __m512i b1 = _mm512_and_si512(_mm512_add_epi32(b0, _mm512_set1_epi32(kHashB)), mask);
    l00 = _mm512_i32gather_ps(_mm512_xor_si512(a0, b0), lattice, 4);
    l10 = _mm512_i32gather_ps(_mm512_xor_si512(a1, b0), lattice, 4);
    l01 = _mm512_i32gather_ps(_mm512_xor_si512(a0, b1), lattice, 4);
    l11 = _mm512_i32gather_ps(_mm512_xor_si512(a1, b1), lattice, 4);
  }
  const __m512 three = _mm512_set1_ps(3.0f), two = _mm512_set1_ps(2.0f);
  tx = _mm512_mul_ps(_mm512_mul_ps(tx, tx), _mm512_sub_ps(three, _mm512_mul_ps(two, tx)));
  ty = _mm512_mul_ps(_mm512_mul_ps(ty, ty), _mm512_sub_ps(three, _mm512_mul_ps(two, ty)));
  const __m512 a = _mm512_add_ps(l00, _mm512_mul_ps(_mm512_sub_ps(l10, l00), tx));
  const __m512 b = _mm512_add_ps(l01, _mm512_mul_ps(_mm512_sub_ps(l11, l01), tx));
  return _mm512_add_ps(a, _mm512_mul_ps(_mm512_sub_ps(b, a), ty));
}

// The octave sum at the sixteen points u[0, 16), v, fp, to out[0, 16).
SACCADE_AVX512_TARGET inline void NoiseBlock16(const float* lattice, __m512d inv, float sc,
                                               const double* u, const double* v, const double* fp,
                                               double* out) {
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  const __m512 fp2 = _mm512_mul_ps(_mm512_set1_ps(2.0f), Load16(fp));
  const __m512 den = _mm512_add_ps(fp2, _mm512_set1_ps(1e-12f));
  const __m512d su_lo = _mm512_mul_pd(_mm512_loadu_pd(u), inv),
                su_hi = _mm512_mul_pd(_mm512_loadu_pd(u + 8), inv);
  const __m512d sv_lo = _mm512_mul_pd(_mm512_loadu_pd(v), inv),
                sv_hi = _mm512_mul_pd(_mm512_loadu_pd(v + 8), inv);
  __m512 sum = zero, norm = zero;
  __mmask16 on = 0xffff;
  float amp = 1, s = sc;
  double pow2 = 1;
  for (int o = 0; o < 3; ++o) {
    const __m512 f = _mm512_div_ps(_mm512_sub_ps(_mm512_set1_ps(s), fp2), den);
    // f < 0 ? 0 : (1 < f ? 1 : f)
    const __m512 upper = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(one, f, _CMP_LT_OQ), f, one);
    const __m512 fade = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(f, zero, _CMP_LT_OQ), upper, zero);
    on &= _mm512_cmp_ps_mask(fade, zero, _CMP_NLE_UQ);  // !(fade <= 0)
    if (!on) break;                                     // no point uses this octave or a finer one
    const __m512d p4 = _mm512_set1_pd(pow2), ox = _mm512_set1_pd(17.3 * o),
                  oy = _mm512_set1_pd(9.1 * o);
    const __m512 val = ValueNoise16(lattice, _mm512_add_pd(_mm512_mul_pd(su_lo, p4), ox),
                                    _mm512_add_pd(_mm512_mul_pd(su_hi, p4), ox),
                                    _mm512_sub_pd(_mm512_mul_pd(sv_lo, p4), oy),
                                    _mm512_sub_pd(_mm512_mul_pd(sv_hi, p4), oy));
    sum = _mm512_mask_add_ps(sum, on, sum,
                             _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(amp), fade), val));
    const __m512 weight =
        o == 0 ? one : _mm512_min_ps(_mm512_mul_ps(_mm512_set1_ps(4.0f), fade), one);
    norm = _mm512_mask_add_ps(norm, on, norm, _mm512_mul_ps(_mm512_set1_ps(amp), weight));
    amp *= 0.55f;
    s *= 0.5f;
    pow2 *= 2.0;
  }
  const __mmask16 positive = _mm512_cmp_ps_mask(norm, zero, _CMP_GT_OQ);
  const __m512 mean = _mm512_maskz_div_ps(positive, sum, _mm512_mask_blend_ps(positive, one, norm));
  _mm512_storeu_pd(out, _mm512_cvtps_pd(_mm512_castps512_ps256(mean)));
  _mm512_storeu_pd(out + 8, _mm512_cvtps_pd(_mm512_extractf32x8_ps(mean, 1)));
}

SACCADE_AVX512_TARGET void NoiseManyAvx512(const float* lattice, double scale, const double* u,
                                           const double* v, const double* fp, size_t n,
                                           double* out) {
  const __m512d inv = _mm512_set1_pd(1.0 / scale);
  const float sc = static_cast<float>(scale);
  size_t k = 0;
  for (; k + 16 <= n; k += 16) NoiseBlock16(lattice, inv, sc, u + k, v + k, fp + k, out + k);
  // Runs are often short (a silhouette's sub-pixel rays, a tile's row of a texture): the
  // last points, padded with copies of the last one, make one more block (each point's
  // value depends on it alone), but for one or two, which cost less one by one.
  if (n - k <= 2) {
    NoiseManyBody(lattice, scale, u + k, v + k, fp + k, n - k, out + k);
    return;
  }
  double pu[16], pv[16], pf[16], po[16];
  for (size_t j = 0; j < 16; ++j) {
    const size_t from = std::min(k + j, n - 1);
    pu[j] = u[from], pv[j] = v[from], pf[j] = fp[from];
  }
  NoiseBlock16(lattice, inv, sc, pu, pv, pf, po);
  std::copy(po, po + (n - k), out + k);
}
SACCADE_AVX512_CODE_END

// FilteredStep(x, a, b, w) for four points, with its comparisons as selects.
SACCADE_AVX2 __m256d FilteredStep4(__m256d x, __m256d va, __m256d vb, __m256d w) {
  // w / 2 as w * 0.5: halving rounds the same either way.
  const __m256d half = _mm256_mul_pd(w, _mm256_set1_pd(0.5));
  const __m256d xm = _mm256_sub_pd(x, half), xp = _mm256_add_pd(x, half);
  const __m256d lo = Select(_mm256_cmp_pd(va, xm, _CMP_LT_OQ), xm, va);  // std::max(a, xm)
  const __m256d hi = Select(_mm256_cmp_pd(xp, vb, _CMP_LT_OQ), xp, vb);  // std::min(b, xp)
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d q = _mm256_div_pd(_mm256_sub_pd(hi, lo), w);
  const __m256d clamped = Select(_mm256_cmp_pd(q, zero, _CMP_LT_OQ), zero, Select(_mm256_cmp_pd(one, q, _CMP_LT_OQ), one, q));
  const __m256d in = _mm256_and_pd(_mm256_cmp_pd(x, va, _CMP_GE_OQ), _mm256_cmp_pd(x, vb, _CMP_LE_OQ));
  const __m256d sharp = _mm256_and_pd(in, one);
  return Select(_mm256_cmp_pd(w, _mm256_set1_pd(1e-9), _CMP_LT_OQ), sharp, clamped);
}

__attribute__((target("avx2"))) void RectMaskManyAvx2(const double* u, const double* v, const double* fp, size_t n,
                                                      const double* rect, double* out) {
  size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d w = _mm256_loadu_pd(fp + k);
    _mm256_storeu_pd(out + k, _mm256_mul_pd(FilteredStep4(_mm256_loadu_pd(u + k), _mm256_set1_pd(rect[0]), _mm256_set1_pd(rect[2]), w),
                                            FilteredStep4(_mm256_loadu_pd(v + k), _mm256_set1_pd(rect[1]), _mm256_set1_pd(rect[3]), w)));
  }
  RectMaskManyBaseline(u + k, v + k, fp + k, n - k, rect, out + k);
}

// RoundHalfAway for four values.
SACCADE_AVX2 __m256d RoundHalfAway4(__m256d x) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d r = _mm256_round_pd(x, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
  const __m256d away = _mm256_cmp_pd(_mm256_andnot_pd(sign, _mm256_sub_pd(x, r)), _mm256_set1_pd(0.5), _CMP_GE_OQ);
  const __m256d step = _mm256_or_pd(_mm256_set1_pd(1.0), _mm256_and_pd(sign, x));  // copysign(1, x)
  return Select(away, _mm256_add_pd(r, step), r);
}

__attribute__((target("avx2"))) void MarkingMaskManyAvx2(const double* u, const double* v, const double* fp, size_t n,
                                                         double lane, double* out) {
  const __m256d vlane = _mm256_set1_pd(lane), half_width = _mm256_set1_pd(0.075), nine = _mm256_set1_pd(9.0);
  size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d x = _mm256_loadu_pd(u + k), y = _mm256_loadu_pd(v + k), w = _mm256_loadu_pd(fp + k);
    const __m256d line = _mm256_mul_pd(RoundHalfAway4(_mm256_div_pd(x, vlane)), vlane);
    const __m256d across = FilteredStep4(x, _mm256_sub_pd(line, half_width), _mm256_add_pd(line, half_width), w);
    const __m256d yy = _mm256_sub_pd(y, _mm256_mul_pd(nine, _mm256_floor_pd(_mm256_div_pd(y, nine))));
    const __m256d along = FilteredStep4(yy, _mm256_setzero_pd(), _mm256_set1_pd(3.0), w);
    _mm256_storeu_pd(out + k, _mm256_mul_pd(across, along));
  }
  MarkingMaskManyBaseline(u + k, v + k, fp + k, n - k, lane, out + k);
}

// SquareIntegral and FilteredSquare for four values.
SACCADE_AVX2 __m256d SquareIntegral4(__m256d x) {
  const __m256d periods = _mm256_floor_pd(_mm256_mul_pd(x, _mm256_set1_pd(0.5)));
  const __m256d part = _mm256_sub_pd(x, _mm256_mul_pd(_mm256_set1_pd(2.0), periods));
  const __m256d one = _mm256_set1_pd(1.0);
  return _mm256_add_pd(periods, Select(_mm256_cmp_pd(part, one, _CMP_LT_OQ), part, one));  // std::min(1.0, part)
}

SACCADE_AVX2 __m256d FilteredSquare4(__m256d x, __m256d w) {
  const __m256d one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
  const __m256d y = _mm256_sub_pd(x, _mm256_mul_pd(two, _mm256_floor_pd(_mm256_mul_pd(x, _mm256_set1_pd(0.5)))));
  const __m256d sharp = Select(_mm256_cmp_pd(y, one, _CMP_LT_OQ), one, _mm256_set1_pd(-1.0));
  const __m256d half = _mm256_mul_pd(w, _mm256_set1_pd(0.5));
  const __m256d band = _mm256_div_pd(_mm256_sub_pd(SquareIntegral4(_mm256_add_pd(x, half)), SquareIntegral4(_mm256_sub_pd(x, half))), w);
  const __m256d smooth = _mm256_sub_pd(_mm256_mul_pd(band, two), one);
  const __m256d wide = Select(_mm256_cmp_pd(w, two, _CMP_GE_OQ), _mm256_setzero_pd(), smooth);
  return Select(_mm256_cmp_pd(w, _mm256_set1_pd(1e-6), _CMP_LT_OQ), sharp, wide);
}

__attribute__((target("avx2"))) void CheckerManyAvx2(const double* u, const double* v, const double* fp, size_t n,
                                                     double cell, double* out) {
  const __m256d vcell = _mm256_set1_pd(cell);
  size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d w = _mm256_div_pd(_mm256_loadu_pd(fp + k), vcell);
    _mm256_storeu_pd(out + k, _mm256_mul_pd(FilteredSquare4(_mm256_div_pd(_mm256_loadu_pd(u + k), vcell), w),
                                            FilteredSquare4(_mm256_div_pd(_mm256_loadu_pd(v + k), vcell), w)));
  }
  CheckerManyBaseline(u + k, v + k, fp + k, n - k, cell, out + k);
}
#undef SACCADE_AVX2

// The masks and Checker kernels above, eight points at a time with AVX-512: the same
// operations in the same order, with masks for the selects.
#define SACCADE_AVX512 SACCADE_AVX512_TARGET inline
SACCADE_AVX512_CODE_BEGIN

SACCADE_AVX512 __m512d Select8(__mmask8 mask, __m512d yes, __m512d no) {
  return _mm512_mask_blend_pd(mask, no, yes);
}

SACCADE_AVX512 __m512d FilteredStep8(__m512d x, __m512d va, __m512d vb, __m512d w) {
  const __m512d half = _mm512_mul_pd(w, _mm512_set1_pd(0.5));
  const __m512d xm = _mm512_sub_pd(x, half), xp = _mm512_add_pd(x, half);
  const __m512d lo = Select8(_mm512_cmp_pd_mask(va, xm, _CMP_LT_OQ), xm, va);  // std::max(a, xm)
  const __m512d hi = Select8(_mm512_cmp_pd_mask(xp, vb, _CMP_LT_OQ), xp, vb);  // std::min(b, xp)
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d q = _mm512_div_pd(_mm512_sub_pd(hi, lo), w);
  const __m512d clamped = Select8(_mm512_cmp_pd_mask(q, zero, _CMP_LT_OQ), zero,
                                  Select8(_mm512_cmp_pd_mask(one, q, _CMP_LT_OQ), one, q));
  const __mmask8 in = _mm512_cmp_pd_mask(x, va, _CMP_GE_OQ) & _mm512_cmp_pd_mask(x, vb, _CMP_LE_OQ);
  const __m512d sharp = _mm512_maskz_mov_pd(in, one);
  return Select8(_mm512_cmp_pd_mask(w, _mm512_set1_pd(1e-9), _CMP_LT_OQ), sharp, clamped);
}

SACCADE_AVX512_TARGET void RectMaskManyAvx512(const double* u, const double* v, const double* fp,
                                              size_t n, const double* rect, double* out) {
  const __m512d u0 = _mm512_set1_pd(rect[0]), v0 = _mm512_set1_pd(rect[1]);
  const __m512d u1 = _mm512_set1_pd(rect[2]), v1 = _mm512_set1_pd(rect[3]);
  size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m512d w = _mm512_loadu_pd(fp + k);
    _mm512_storeu_pd(out + k, _mm512_mul_pd(FilteredStep8(_mm512_loadu_pd(u + k), u0, u1, w),
                                            FilteredStep8(_mm512_loadu_pd(v + k), v0, v1, w)));
  }
  RectMaskManyAvx2(u + k, v + k, fp + k, n - k, rect, out + k);
}

SACCADE_AVX512 __m512d RoundHalfAway8(__m512d x) {
  const __m512d r = _mm512_roundscale_pd(x, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
  const __mmask8 away =
      _mm512_cmp_pd_mask(_mm512_abs_pd(_mm512_sub_pd(x, r)), _mm512_set1_pd(0.5), _CMP_GE_OQ);
  const __m512d step = _mm512_castsi512_pd(
      _mm512_or_si512(_mm512_castpd_si512(_mm512_set1_pd(1.0)),
                      _mm512_and_si512(_mm512_castpd_si512(_mm512_set1_pd(-0.0)),
                                       _mm512_castpd_si512(x))));  // copysign(1, x)
  return Select8(away, _mm512_add_pd(r, step), r);
}

SACCADE_AVX512 __m512d Floor8(__m512d x) {
  return _mm512_roundscale_pd(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
}

SACCADE_AVX512_TARGET void MarkingMaskManyAvx512(const double* u, const double* v, const double* fp,
                                                 size_t n, double lane, double* out) {
  const __m512d vlane = _mm512_set1_pd(lane), half_width = _mm512_set1_pd(0.075),
                nine = _mm512_set1_pd(9.0);
  size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m512d x = _mm512_loadu_pd(u + k), y = _mm512_loadu_pd(v + k),
                  w = _mm512_loadu_pd(fp + k);
    const __m512d line = _mm512_mul_pd(RoundHalfAway8(_mm512_div_pd(x, vlane)), vlane);
    const __m512d across =
        FilteredStep8(x, _mm512_sub_pd(line, half_width), _mm512_add_pd(line, half_width), w);
    const __m512d yy = _mm512_sub_pd(y, _mm512_mul_pd(nine, Floor8(_mm512_div_pd(y, nine))));
    const __m512d along = FilteredStep8(yy, _mm512_setzero_pd(), _mm512_set1_pd(3.0), w);
    _mm512_storeu_pd(out + k, _mm512_mul_pd(across, along));
  }
  MarkingMaskManyAvx2(u + k, v + k, fp + k, n - k, lane, out + k);
}

SACCADE_AVX512 __m512d SquareIntegral8(__m512d x) {
  const __m512d periods = Floor8(_mm512_mul_pd(x, _mm512_set1_pd(0.5)));
  const __m512d part = _mm512_sub_pd(x, _mm512_mul_pd(_mm512_set1_pd(2.0), periods));
  const __m512d one = _mm512_set1_pd(1.0);
  return _mm512_add_pd(periods, Select8(_mm512_cmp_pd_mask(part, one, _CMP_LT_OQ), part, one));
}

SACCADE_AVX512 __m512d FilteredSquare8(__m512d x, __m512d w) {
  const __m512d one = _mm512_set1_pd(1.0), two = _mm512_set1_pd(2.0);
  const __m512d y =
      _mm512_sub_pd(x, _mm512_mul_pd(two, Floor8(_mm512_mul_pd(x, _mm512_set1_pd(0.5)))));
  const __m512d sharp = Select8(_mm512_cmp_pd_mask(y, one, _CMP_LT_OQ), one, _mm512_set1_pd(-1.0));
  const __m512d half = _mm512_mul_pd(w, _mm512_set1_pd(0.5));
  const __m512d band = _mm512_div_pd(_mm512_sub_pd(SquareIntegral8(_mm512_add_pd(x, half)),
                                                   SquareIntegral8(_mm512_sub_pd(x, half))),
                                     w);
  const __m512d smooth = _mm512_sub_pd(_mm512_mul_pd(band, two), one);
  const __m512d wide = Select8(_mm512_cmp_pd_mask(w, two, _CMP_GE_OQ), _mm512_setzero_pd(), smooth);
  return Select8(_mm512_cmp_pd_mask(w, _mm512_set1_pd(1e-6), _CMP_LT_OQ), sharp, wide);
}

SACCADE_AVX512_TARGET void CheckerManyAvx512(const double* u, const double* v, const double* fp,
                                             size_t n, double cell, double* out) {
  const __m512d vcell = _mm512_set1_pd(cell);
  size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m512d w = _mm512_div_pd(_mm512_loadu_pd(fp + k), vcell);
    _mm512_storeu_pd(
        out + k, _mm512_mul_pd(FilteredSquare8(_mm512_div_pd(_mm512_loadu_pd(u + k), vcell), w),
                               FilteredSquare8(_mm512_div_pd(_mm512_loadu_pd(v + k), vcell), w)));
  }
  CheckerManyAvx2(u + k, v + k, fp + k, n - k, cell, out + k);
}
SACCADE_AVX512_CODE_END
#undef SACCADE_AVX512
#endif

class UniformTex final : public Texture {
 public:
  explicit UniformTex(Rgb c) : c_(c) {}
  Rgb at(double, double, double, double) const override { return c_; }

 private:
  Rgb c_;
};

class CheckerTex final : public Texture {
 public:
  CheckerTex(double cell, Rgb a, Rgb b) : cell_(cell), a_(a), b_(b) {}
  Rgb at(double u, double v, double fp, double) const override {
    double s;  // product of filtered square waves: +1 on `a` cells
    CheckerManyBaseline(&u, &v, &fp, 1, cell_, &s);
    return Mix(b_, a_, 0.5 + 0.5 * s);
  }
  void at_many(const double* u, const double* v, const double* fp, size_t n, double, Rgb* out) const override {
    static const CheckerManyFn many =
        SACCADE_AVX512_OR(CheckerManyAvx512, SACCADE_AVX2_OR(CheckerManyAvx2, CheckerManyBaseline));
    double s[kBlock];
    ForBlocks(n, [&](size_t k0, size_t nb) {
      many(u + k0, v + k0, fp + k0, nb, cell_, s);
      for (size_t k = 0; k < nb; ++k) out[k0 + k] = Mix(b_, a_, 0.5 + 0.5 * s[k]);
    });
  }

 private:
  double cell_;
  Rgb a_, b_;
};

class StripesTex final : public Texture {
 public:
  StripesTex(double period, Rgb a, Rgb b) : half_(period / 2), a_(a), b_(b) {}
  Rgb at(double u, double, double fp, double) const override {
    return Mix(b_, a_, 0.5 + 0.5 * FilteredSquare(u / half_, fp / half_));
  }

 private:
  double half_;
  Rgb a_, b_;
};

class NoiseTex final : public Texture {
 public:
  NoiseTex(double scale, Rgb base, double contrast, unsigned seed) : scale_(scale), base_(base), contrast_(contrast) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(-1, 1);
    for (auto& v : lattice_) v = d(rng);
  }
  Rgb at(double u, double v, double fp, double) const override {
    double n;
    NoiseManyBody(lattice_, scale_, &u, &v, &fp, 1, &n);
    return Shade(n);
  }
  void at_many(const double* u, const double* v, const double* fp, size_t n, double, Rgb* out) const override {
    static const NoiseManyFn many =
        SACCADE_AVX512_OR(NoiseManyAvx512, SACCADE_AVX2_OR(NoiseManyAvx2, NoiseManyBaseline));
    double noise[kBlock];
    ForBlocks(n, [&](size_t k0, size_t nb) {
      many(lattice_, scale_, u + k0, v + k0, fp + k0, nb, noise);
      for (size_t k = 0; k < nb; ++k) out[k0 + k] = Shade(noise[k]);
    });
  }

 private:
  Rgb Shade(double n) const { return base_ * static_cast<float>(std::clamp(1.0 + contrast_ * n, 0.02, 2.0)); }
  double scale_;
  Rgb base_;
  double contrast_;
  float lattice_[kLattice];
};

class RoadTex final : public Texture {
 public:
  RoadTex(double lane, unsigned seed) : lane_(lane), asphalt_(0.8, Rgb(0.22f, 0.22f, 0.23f), 0.35, seed) {}
  // Lane markings: 0.15 m wide lines at every multiple of lane_, dashed 3 m on / 6 m off along v.
  Rgb at(double u, double v, double fp, double t) const override {
    double m;
    MarkingMaskManyBaseline(&u, &v, &fp, 1, lane_, &m);
    return Mix(asphalt_.at(u, v, fp, t), kPaint, m);
  }
  void at_many(const double* u, const double* v, const double* fp, size_t n, double t, Rgb* out) const override {
    static const MarkingMaskManyFn marking = SACCADE_AVX512_OR(
        MarkingMaskManyAvx512, SACCADE_AVX2_OR(MarkingMaskManyAvx2, MarkingMaskManyBaseline));
    asphalt_.at_many(u, v, fp, n, t, out);
    double m[kBlock];
    ForBlocks(n, [&](size_t k0, size_t nb) {
      marking(u + k0, v + k0, fp + k0, nb, lane_, m);
      for (size_t k = 0; k < nb; ++k) out[k0 + k] = Mix(out[k0 + k], kPaint, m[k]);
    });
  }

 private:
  static inline const Rgb kPaint{0.85f, 0.85f, 0.8f};
  double lane_;
  NoiseTex asphalt_;
};

class CarRearTex final : public Texture {
 public:
  CarRearTex(double w, double h, Rgb body)
      : body_(body),
        parts_{{{0.15 * w, 0.58 * h, 0.85 * w, 0.92 * h}, Rgb(0.05f, 0.06f, 0.08f)},  // rear window
               {{0.03 * w, 0.42 * h, 0.2 * w, 0.52 * h}, Rgb(0.75f, 0.08f, 0.06f)},   // left light
               {{0.8 * w, 0.42 * h, 0.97 * w, 0.52 * h}, Rgb(0.75f, 0.08f, 0.06f)},   // right light
               {{0.4 * w, 0.25 * h, 0.6 * w, 0.33 * h}, Rgb(0.92f, 0.92f, 0.9f)},     // plate
               {{0.0, 0.1 * h, w, 0.2 * h}, Rgb(0.08f, 0.08f, 0.08f)},                // bumper
               {{0.05 * w, 0.0, 0.25 * w, 0.1 * h}, Rgb(0.02f, 0.02f, 0.02f)},        // tyres
               {{0.75 * w, 0.0, 0.95 * w, 0.1 * h}, Rgb(0.02f, 0.02f, 0.02f)}} {}
  Rgb at(double u, double v, double fp, double) const override {
    Rgb c = body_;
    for (const Part& p : parts_) c = Mix(c, p.colour, RectMask(u, v, fp, p.rect));
    return c;
  }
  // Part by part over a block of points, each part's mask four points at a time.
  void at_many(const double* u, const double* v, const double* fp, size_t n, double, Rgb* out) const override {
    static const RectMaskManyFn rect_mask = SACCADE_AVX512_OR(
        RectMaskManyAvx512, SACCADE_AVX2_OR(RectMaskManyAvx2, RectMaskManyBaseline));
    double m[kBlock];
    ForBlocks(n, [&](size_t k0, size_t nb) {
      for (size_t k = 0; k < nb; ++k) out[k0 + k] = body_;
      for (const Part& p : parts_) {
        rect_mask(u + k0, v + k0, fp + k0, nb, p.rect, m);
        // Mixing in a part of weight 0 leaves a colour as it is (c * 1 + p * 0 is c):
        // a block the part does not touch skips it.
        bool touched = false;
        for (size_t k = 0; k < nb; ++k) touched |= m[k] != 0.0;
        if (!touched) continue;
        for (size_t k = 0; k < nb; ++k) out[k0 + k] = Mix(out[k0 + k], p.colour, m[k]);
      }
    });
  }

 private:
  struct Part {
    double rect[4];  // u0, v0, u1, v1
    Rgb colour;
  };
  Rgb body_;
  Part parts_[7];
};

class ClothingTex final : public Texture {
 public:
  ClothingTex(Rgb top, Rgb bottom, double h, unsigned seed)
      : top_(top), bottom_(bottom), h_(h), noise_(0.15, Rgb(1, 1, 1), 0.25, seed) {}
  Rgb at(double u, double v, double fp, double t) const override {
    const double upper = FilteredStep(v, 0.45 * h_, 0.85 * h_, fp);
    const double head = FilteredStep(v, 0.85 * h_, h_, fp);
    Rgb c = Mix(bottom_, top_, upper);
    c = Mix(c, Rgb(0.75f, 0.6f, 0.5f), head);
    const Rgb n = noise_.at(u, v, fp, t);
    return Rgb(c[0] * n[0], c[1] * n[1], c[2] * n[2]);
  }

 private:
  Rgb top_, bottom_;
  double h_;
  NoiseTex noise_;
};

class BlinkingBoardTex final : public Texture {
 public:
  BlinkingBoardTex(int cols, int rows, double sq, double margin, double period, double ramp)
      : cols_(cols), rows_(rows), sq_(sq), margin_(margin), period_(period), ramp_(ramp) {}
  Rgb at(double u, double v, double fp, double t) const override {
    const Rgb white(0.9f, 0.9f, 0.9f), black(0.08f, 0.08f, 0.08f);
    const double to_white = whiteness(t);
    if (to_white >= 1) return white;
    const double x = u - margin_, y = v - margin_;
    const double inside = FilteredStep(x, 0, cols_ * sq_, fp) * FilteredStep(y, 0, rows_ * sq_, fp);
    const double w = fp / sq_;
    // The cell at (0, 0) is black, as OpenCV's printed boards are.
    const double s = FilteredSquare(x / sq_, w) * FilteredSquare(y / sq_, w);
    const Rgb board = Mix(white, Mix(white, black, 0.5 + 0.5 * s), inside);
    return Mix(board, white, to_white);
  }
  void append_state(double t, std::vector<double>* state) const override { state->push_back(whiteness(t)); }

 private:
  // How white the screen is: 0 showing the board, 1 all white; an LCD takes
  // `ramp_` seconds to switch, in both directions.
  double whiteness(double t) const {
    if (period_ <= 0) return 0;
    const double in = (t / period_ - std::floor(t / period_)) * period_;  // seconds into the period
    const double half = period_ / 2;
    if (t < ramp_ && in < half) return 0;  // the recording starts on the board
    return in >= half ? std::clamp((in - half) / ramp_, 0.0, 1.0) : 1.0 - std::clamp(in / ramp_, 0.0, 1.0);
  }

  int cols_, rows_;
  double sq_, margin_, period_, ramp_;
};

class PatchTex final : public Texture {
 public:
  PatchTex(TexturePtr outer, TexturePtr inner, double u0, double v0, double u1, double v1)
      : outer_(std::move(outer)), inner_(std::move(inner)), rect_{u0, v0, u1, v1} {}
  Rgb at(double u, double v, double fp, double t) const override {
    const double m = RectMask(u, v, fp, rect_);
    switch (Side(m)) {
      case kOuter: return outer_->at(u, v, fp, t);
      case kInner: return inner_->at(u, v, fp, t);
      default: return Mix(outer_->at(u, v, fp, t), inner_->at(u, v, fp, t), m);
    }
  }
  void append_state(double t, std::vector<double>* state) const override {
    outer_->append_state(t, state);
    inner_->append_state(t, state);
  }
  // Blocks of points: each texture is evaluated over the runs of points that need it
  // (the outer outside the rectangle and on its edge, the inner inside and on the
  // edge), in place; then each point takes at()'s case. A block is a run of pixels
  // along an image row, so the rectangle's edges cut it into a few runs.
  void at_many(const double* u, const double* v, const double* fp, size_t n, double t, Rgb* out) const override {
    static const RectMaskManyFn rect_mask = SACCADE_AVX512_OR(
        RectMaskManyAvx512, SACCADE_AVX2_OR(RectMaskManyAvx2, RectMaskManyBaseline));
    double m[kBlock];
    int side[kBlock];
    RgbBlock outer_block, inner_block;
    Rgb* const outer = outer_block.v;
    Rgb* const inner = inner_block.v;
    ForBlocks(n, [&](size_t k0, size_t nb) {
      rect_mask(u + k0, v + k0, fp + k0, nb, rect_, m);
      size_t outside = 0, inside = 0;
      for (size_t k = 0; k < nb; ++k) {
        side[k] = Side(m[k]);
        outside += side[k] == kOuter;
        inside += side[k] == kInner;
      }
      // A block all on one side (the most common) is that texture's alone.
      if (outside == nb || inside == nb) {
        (outside == nb ? *outer_ : *inner_).at_many(u + k0, v + k0, fp + k0, nb, t, out + k0);
        return;
      }
      // tex at every point not on the side `other`, run by run.
      const auto evaluate = [&](const Texture& tex, int other, Rgb* result) {
        for (size_t k = 0; k < nb;) {
          if (side[k] == other) {
            ++k;
            continue;
          }
          size_t end = k + 1;
          while (end < nb && side[end] != other) ++end;
          tex.at_many(u + k0 + k, v + k0 + k, fp + k0 + k, end - k, t, result + k);
          k = end;
        }
      };
      evaluate(*outer_, kInner, outer);
      evaluate(*inner_, kOuter, inner);
      for (size_t k = 0; k < nb; ++k)
        out[k0 + k] = side[k] == kOuter
                          ? outer[k]
                          : (side[k] == kInner ? inner[k] : Mix(outer[k], inner[k], m[k]));
    });
  }

 private:
  // at()'s three cases of the mask m.
  enum { kOuter, kInner, kMixed };
  // m <= 0 ? kOuter : (m >= 1 ? kInner : kMixed), without branches (NaN: mixed).
  static int Side(double m) {
    return static_cast<int>(!(m <= 0)) * (kMixed - static_cast<int>(m >= 1));
  }
  TexturePtr outer_, inner_;
  double rect_[4];  // u0, v0, u1, v1
};

// Two textures mixed by a third's luminance: b where it is above threshold +
// softness / 2, a below threshold - softness / 2, a smooth step between (natural
// ground: patches of one material in another, with soft borders).
class BlendTex final : public Texture {
 public:
  BlendTex(TexturePtr mask, TexturePtr a, TexturePtr b, double threshold, double softness)
      : mask_(std::move(mask)), a_(std::move(a)), b_(std::move(b)), lo_(threshold - softness / 2),
        width_(std::max(softness, 1e-6)) {}
  Rgb at(double u, double v, double fp, double t) const override {
    const double m = Weight(Luminance(mask_->at(u, v, fp, t)));
    if (m <= 0) return a_->at(u, v, fp, t);
    if (m >= 1) return b_->at(u, v, fp, t);
    return Mix(a_->at(u, v, fp, t), b_->at(u, v, fp, t), m);
  }
  void append_state(double t, std::vector<double>* state) const override {
    mask_->append_state(t, state);
    a_->append_state(t, state);
    b_->append_state(t, state);
  }
  // Each texture's at_many over the whole block: the mask varies slowly, so a
  // block is rarely on one side only, and the vectorised noise beats gathering.
  void at_many(const double* u, const double* v, const double* fp, size_t n, double t, Rgb* out) const override {
    RgbBlock m_block, a_block, b_block;
    Rgb* const m = m_block.v;
    Rgb* const a = a_block.v;
    Rgb* const b = b_block.v;
    ForBlocks(n, [&](size_t k0, size_t nb) {
      mask_->at_many(u + k0, v + k0, fp + k0, nb, t, m);
      a_->at_many(u + k0, v + k0, fp + k0, nb, t, a);
      b_->at_many(u + k0, v + k0, fp + k0, nb, t, b);
      for (size_t k = 0; k < nb; ++k) out[k0 + k] = Mix(a[k], b[k], Weight(Luminance(m[k])));
    });
  }

 private:
  double Weight(double lum) const {
    const double x = Clamp01((lum - lo_) / width_);
    return x * x * (3 - 2 * x);
  }
  TexturePtr mask_, a_, b_;
  double lo_, width_;
};

}  // namespace

TexturePtr Uniform(Rgb c) { return std::make_shared<UniformTex>(c); }
TexturePtr Checker(double cell, Rgb a, Rgb b) { return std::make_shared<CheckerTex>(cell, a, b); }
TexturePtr Stripes(double period, Rgb a, Rgb b) { return std::make_shared<StripesTex>(period, a, b); }
TexturePtr Noise(double scale, Rgb base, double contrast, unsigned seed) {
  return std::make_shared<NoiseTex>(scale, base, contrast, seed);
}
TexturePtr Road(double lane, unsigned seed) { return std::make_shared<RoadTex>(lane, seed); }
TexturePtr CarRear(double w, double h, Rgb body) { return std::make_shared<CarRearTex>(w, h, body); }
TexturePtr Clothing(Rgb top, Rgb bottom, double h, unsigned seed) {
  return std::make_shared<ClothingTex>(top, bottom, h, seed);
}
TexturePtr BlinkingCheckerboard(int cols, int rows, double sq, double margin, double period, double ramp) {
  return std::make_shared<BlinkingBoardTex>(cols, rows, sq, margin, period, std::max(ramp, 1e-6));
}
TexturePtr Patch(TexturePtr outer, TexturePtr inner, double u0, double v0, double u1, double v1) {
  return std::make_shared<PatchTex>(std::move(outer), std::move(inner), u0, v0, u1, v1);
}
TexturePtr Blend(TexturePtr mask, TexturePtr a, TexturePtr b, double threshold, double softness) {
  return std::make_shared<BlendTex>(std::move(mask), std::move(a), std::move(b), threshold, softness);
}

}  // namespace saccade::sim
