// Choosing a hot loop's build for the CPU at run time. A file compiles the loop
// for the baseline and, where SACCADE_X86_DISPATCH is 1, again in a function
// marked __attribute__((target("avx2"))) (or "avx2,fma", or SACCADE_AVX512_TARGET);
// SACCADE_AVX2_OR picks one once, e.g. `static const Fn f = SACCADE_AVX2_OR(LoopAvx2,
// LoopBaseline);`, and SACCADE_AVX512_OR(LoopAvx512, SACCADE_AVX2_OR(...)) one of three.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SACCADE_X86_DISPATCH 1
#else
#define SACCADE_X86_DISPATCH 0
#endif

#if SACCADE_X86_DISPATCH
#include <cstdlib>
#endif

namespace saccade {

// Whether the CPU has AVX-512 (F, DQ, BW and VL), unless the environment sets
// SACCADE_NO_AVX512 (to compare the builds on one machine: their results are the same).
inline bool CpuHasAvx512() {
#if SACCADE_X86_DISPATCH
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                          __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl") &&
                          std::getenv("SACCADE_NO_AVX512") == nullptr;
  return has;
#else
  return false;
#endif
}

}  // namespace saccade

#if SACCADE_X86_DISPATCH
// A loop compiled again for AVX-512 with 512-bit vectors (full width on recent cores,
// where the AVX2 build uses half the vector units). Clang ignores a target attribute
// that names GCC's vector-width option, and has its own attribute for it.
#if defined(__clang__)
#define SACCADE_AVX512_TARGET \
  __attribute__((target("avx512f,avx512dq,avx512bw,avx512vl"), min_vector_width(512)))
#else
#define SACCADE_AVX512_TARGET \
  __attribute__((target("avx512f,avx512dq,avx512bw,avx512vl,prefer-vector-width=512")))
#endif
#define SACCADE_AVX512_OR(avx512, other) (::saccade::CpuHasAvx512() ? (avx512) : (other))
// Around hand-written AVX-512 code: GCC 12's conversions start from an undefined vector,
// which its -Wmaybe-uninitialized takes for a read of one (clang has no such warning).
#if defined(__clang__)
#define SACCADE_AVX512_CODE_BEGIN
#define SACCADE_AVX512_CODE_END
#else
#define SACCADE_AVX512_CODE_BEGIN \
  _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"")
#define SACCADE_AVX512_CODE_END _Pragma("GCC diagnostic pop")
#endif
#define SACCADE_AVX2_OR(avx2, baseline) (__builtin_cpu_supports("avx2") ? (avx2) : (baseline))
#define SACCADE_AVX2_FMA_OR(avx2_fma, baseline) \
  (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? (avx2_fma) : (baseline))
#else
// The AVX2 and AVX-512 builds do not exist here, so they are not named.
#define SACCADE_AVX512_OR(avx512, other) (other)
#define SACCADE_AVX2_OR(avx2, baseline) (baseline)
#define SACCADE_AVX2_FMA_OR(avx2_fma, baseline) (baseline)
#endif
