#include "engine/repr/bilateral.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/core/cpu_dispatch.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

// The AVX2 instantiation passes 32-byte vectors only between always-inlined
// functions of one AVX2 function, so no call crosses the ABI that GCC warns about.
#if defined(__GNUC__)  // GCC and Clang
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace saccade::repr {

namespace {

// e^x for x <= 0: x = n ln 2 + r with |r| <= ln 2 / 2, e^r by the polynomial of
// the Cephes library's expf (relative error about 1e-7), 2^n built in the exponent
// bits. Below -87 the argument is clamped (the result is then about 1e-38).
template <typename VF, typename VI>
inline __attribute__((always_inline)) VF ExpNonPositive(VF x) {
  x = x < -87.0f ? VF{} - 87.0f : x;
  // Truncating y - 1/2 rounds y <= 0 to a nearest integer.
  const VI n = __builtin_convertvector(x * 1.44269504088896341f - 0.5f, VI);
  const VF nf = __builtin_convertvector(n, VF);
  VF r = x - nf * 0.693359375f;
  r = r - nf * -2.12194440e-4f;
  VF y = r * 1.9875691500e-4f + 1.3981999507e-3f;
  y = y * r + 8.3334519073e-3f;
  y = y * r + 4.1665795894e-2f;
  y = y * r + 1.6666665459e-1f;
  y = y * r + 5.0000001201e-1f;
  y = y * r * r + r + 1.0f;
  const VI bits = (n + 127) << 23;
  VF pow2n;
  std::memcpy(&pow2n, &bits, sizeof pow2n);
  return y * pow2n;
}

template <typename VF>
inline __attribute__((always_inline)) VF Load(const float* p) {
  VF v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <typename VF>
inline __attribute__((always_inline)) void Store(float* p, VF v) {
  std::memcpy(p, &v, sizeof v);
}

// The range weights of the pairs (a[k], b[k]) of one vector, into w: pointers only, so
// that an AVX2 caller passes no vector to this baseline-compiled template.
// Where every argument of a vector is zero (both ends of each pair equal: most pairs
// of a sparse surface, whose empty pixels share one value) the weights are the space
// weight itself, which ExpNonPositive(0) = 1 would give to the bit.
template <typename VF, typename VI>
inline __attribute__((always_inline)) void PairWeights(const float* a, const float* b, float range_coeff,
                                                       float space_weight, float* w) {
  const VF d = Load<VF>(b) - Load<VF>(a);
  const VF x = range_coeff * (d * d);
  const VI nonzero = x != 0.0f;
  constexpr int kN = static_cast<int>(sizeof(VF) / sizeof(float));
  int32_t lanes[kN];
  std::memcpy(lanes, &nonzero, sizeof lanes);
  int32_t any = 0;
  for (int k = 0; k < kN; ++k) any |= lanes[k];
  if (any == 0) {
    for (int k = 0; k < kN; ++k) w[k] = space_weight;
    return;
  }
  Store(w, space_weight * ExpNonPositive<VF, VI>(x));
}

// For x in [x0, x1): the weight of the pair (a[x], b[x]) added to both ends' sums.
// Written once for GCC/Clang vector types of any width and compiled twice: for SSE2
// (the baseline) and for AVX2 with FMA, chosen at run time.
template <typename VF, typename VI>
inline __attribute__((always_inline)) void PairPass(const float* a, const float* b, float* sa, float* wa, float* sb,
                                                    float* wb, int x0, int x1, float range_coeff, float space_weight) {
  constexpr int kN = static_cast<int>(sizeof(VF) / sizeof(float));
  int x = x0;
  for (; x + kN <= x1; x += kN) {
    const VF va = Load<VF>(a + x), vb = Load<VF>(b + x);
    alignas(sizeof(VF)) float weights[kN];
    PairWeights<VF, VI>(a + x, b + x, range_coeff, space_weight, weights);
    const VF wk = Load<VF>(weights);
    Store(sa + x, Load<VF>(sa + x) + wk * vb);
    Store(wa + x, Load<VF>(wa + x) + wk);
    Store(sb + x, Load<VF>(sb + x) + wk * va);
    Store(wb + x, Load<VF>(wb + x) + wk);
  }
  for (; x < x1; ++x) {
    const float d = b[x] - a[x];
    const float wk = space_weight * std::exp(range_coeff * d * d);
    sa[x] += wk * b[x];
    wa[x] += wk;
    sb[x] += wk * a[x];
    wb[x] += wk;
  }
}

using PairPassFn = void (*)(const float*, const float*, float*, float*, float*, float*, int, int, float, float);

typedef float F4 __attribute__((vector_size(16)));
typedef int32_t I4 __attribute__((vector_size(16)));
void PairPass4(const float* a, const float* b, float* sa, float* wa, float* sb, float* wb, int x0, int x1, float rc,
               float sw) {
  PairPass<F4, I4>(a, b, sa, wa, sb, wb, x0, x1, rc, sw);
}

#if SACCADE_X86_DISPATCH
typedef float F8 __attribute__((vector_size(32)));
typedef int32_t I8 __attribute__((vector_size(32)));
__attribute__((target("avx2,fma"))) void PairPass8(const float* a, const float* b, float* sa, float* wa, float* sb,
                                                   float* wb, int x0, int x1, float rc, float sw) {
  PairPass<F8, I8>(a, b, sa, wa, sb, wb, x0, x1, rc, sw);
}

// PairPass8 for the pairs within a row (dy = 0) at 0 < dx < 8, with the same result
// to the bit. There, each block of eight adds to sums [x, x + 8) and then to
// [x + dx, x + dx + 8); the next block's load overlaps that last store only in part,
// which the processor cannot forward, so each block waited for its stores to reach
// the cache. Here the second add of each block is kept in registers and applied with
// the next block's first, in the same order per pixel: for lanes j >= dx the block's
// own pair comes first, then the pair from x + j - dx; for lanes j < dx the pair of
// the previous block (from x + j - dx) comes first. The first block's missing pairs
// add -0, which leaves every value as it is.
__attribute__((target("avx2,fma"))) void RowPairPass8(const float* a, float* s, float* ws, int dx, int x1, float rc,
                                                      float sw) {
  const __m256i shift = _mm256_and_si256(_mm256_sub_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32(dx)),
                                         _mm256_set1_epi32(7));
  // Lanes j >= dx: all bits set.
  const __m256 own_first = _mm256_castsi256_ps(
      _mm256_cmpgt_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32(dx - 1)));
  __m256 w_prev = _mm256_set1_ps(-0.0f), a_prev = _mm256_setzero_ps();
  int x = 0;
  for (; x + 8 <= x1; x += 8) {
    const __m256 va = _mm256_loadu_ps(a + x), vb = _mm256_loadu_ps(a + x + dx);
    alignas(32) float weights[8];
    PairWeights<F8, I8>(a + x, a + x + dx, rc, sw, weights);
    const __m256 wk = _mm256_load_ps(weights);
    // The pairs from x + j - dx: this block's lanes below, the previous block's above.
    const __m256 w_sh = _mm256_blendv_ps(_mm256_permutevar8x32_ps(w_prev, shift), _mm256_permutevar8x32_ps(wk, shift),
                                         own_first);
    const __m256 a_sh = _mm256_blendv_ps(_mm256_permutevar8x32_ps(a_prev, shift), _mm256_permutevar8x32_ps(va, shift),
                                         own_first);
    const __m256 w1 = _mm256_blendv_ps(w_sh, wk, own_first), v1 = _mm256_blendv_ps(a_sh, vb, own_first);
    const __m256 w2 = _mm256_blendv_ps(wk, w_sh, own_first), v2 = _mm256_blendv_ps(vb, a_sh, own_first);
    _mm256_storeu_ps(s + x, _mm256_fmadd_ps(w2, v2, _mm256_fmadd_ps(w1, v1, _mm256_loadu_ps(s + x))));
    _mm256_storeu_ps(ws + x, _mm256_add_ps(_mm256_add_ps(_mm256_loadu_ps(ws + x), w1), w2));
    w_prev = wk;
    a_prev = va;
  }
  // The last block's pairs into [x, x + dx), as its store would have left them; the
  // rest (fewer than eight pixels) by PairPass8's own one-pixel loop.
  if (x > 0) {
    alignas(32) float wl[8], al[8];
    _mm256_store_ps(wl, w_prev);
    _mm256_store_ps(al, a_prev);
    for (int j = 0; j < dx; ++j) {
      s[x + j] = std::fma(wl[8 - dx + j], al[8 - dx + j], s[x + j]);
      ws[x + j] += wl[8 - dx + j];
    }
  }
  PairPass<F8, I8>(a, a + dx, s, ws, s + dx, ws + dx, x, x1, rc, sw);
}
#endif

}  // namespace

void BilateralFilter(const cv::Mat& src, cv::Mat& dst, int diameter, double sigma_range, double sigma_space) {
  detail::BilateralFilter(src, dst, diameter, sigma_range, sigma_space, true);
}

namespace detail {

void BilateralFilter(const cv::Mat& src, cv::Mat& dst, int diameter, double sigma_range, double sigma_space,
                     bool row_pairs_in_registers) {
  CV_Assert(src.type() == CV_32FC1 && src.data != dst.data);
  if (src.empty() || sigma_range <= 1e-6 || sigma_space <= 1e-6) {
    src.copyTo(dst);
    return;
  }
  const int radius = std::max(1, diameter <= 0 ? static_cast<int>(std::lround(sigma_space * 1.5)) : diameter / 2);
  const float range_coeff = static_cast<float>(-0.5 / (sigma_range * sigma_range));
  const double space_coeff = -0.5 / (sigma_space * sigma_space);
  cv::Mat padded;
  cv::copyMakeBorder(src, padded, radius, radius, radius, radius, cv::BORDER_REFLECT_101);
  // A pair of pixels has one weight for both: each pair is visited once, from the
  // upper (or, in a row, the left) one, by the half of the disc's offsets with
  // dy > 0 or dy = 0 < dx; both ends accumulate it. Rows are done in order, so a
  // row is complete once its own pairs are (those with rows above came before),
  // and the sums live in a ring of radius + 1 padded rows.
  struct Offset {
    int dy, dx;
    float space_weight;
  };
  std::vector<Offset> half;
  for (int i = 0; i <= radius; ++i)
    for (int j = -radius; j <= radius; ++j) {
      const double r = std::sqrt(static_cast<double>(i * i + j * j));
      if (r > radius || (i == 0 && j <= 0)) continue;
      half.push_back({i, j, static_cast<float>(std::exp(r * r * space_coeff))});
    }
  const int wp = padded.cols, hp = padded.rows, ring = radius + 1;
  std::vector<float> sum(static_cast<size_t>(ring) * static_cast<size_t>(wp));
  std::vector<float> wsum(sum.size());
  const auto ring_row = [&](std::vector<float>& v, int y) { return v.data() + static_cast<size_t>(y % ring) * static_cast<size_t>(wp); };
  // Row y's sums start from its own value with weight 1.
  const auto start_row = [&](int y) {
    const float* p = padded.ptr<float>(y);
    std::copy_n(p, wp, ring_row(sum, y));
    std::fill_n(ring_row(wsum, y), wp, 1.0f);
  };
  for (int y = 0; y < std::min(ring, hp); ++y) start_row(y);
  dst.create(src.size(), CV_32FC1);
  static const PairPassFn pair_pass = SACCADE_AVX2_FMA_OR(PairPass8, PairPass4);
#if SACCADE_X86_DISPATCH
  static const bool avx2 = SACCADE_AVX2_FMA_OR(true, false);
  const bool row_pairs = row_pairs_in_registers && avx2;
#endif
  for (int y = 0; y < hp; ++y) {
    const float* a = padded.ptr<float>(y);
    for (const Offset& o : half) {
      if (y + o.dy >= hp) continue;
      const float* b = padded.ptr<float>(y + o.dy) + o.dx;
      float* sa = ring_row(sum, y);
      float* wa = ring_row(wsum, y);
      float* sb = ring_row(sum, y + o.dy) + o.dx;
      float* wb = ring_row(wsum, y + o.dy) + o.dx;
      // Pixels x of row y whose partner x + dx is in the padded row.
      const int x0 = std::max(0, -o.dx), x1 = std::min(wp, wp - o.dx);
#if SACCADE_X86_DISPATCH
      if (row_pairs && o.dy == 0 && o.dx > 0 && o.dx < 8) {
        RowPairPass8(a, sa, wa, o.dx, x1, range_coeff, o.space_weight);
        continue;
      }
#endif
      pair_pass(a, b, sa, wa, sb, wb, x0, x1, range_coeff, o.space_weight);
    }
    // Row y is complete: an output row if inside the border; its ring slot goes to row y + ring.
    if (y >= radius && y < hp - radius) {
      const float* s = ring_row(sum, y) + radius;
      const float* ws = ring_row(wsum, y) + radius;
      float* out = dst.ptr<float>(y - radius);
      for (int x = 0; x < src.cols; ++x) out[x] = s[x] / ws[x];
    }
    if (y + ring < hp) start_row(y + ring);
  }
}

}  // namespace detail

}  // namespace saccade::repr
