// Choosing a hot loop's build for the CPU at run time. A file compiles the loop
// for the baseline and, where SACCADE_X86_DISPATCH is 1, again in a function
// marked __attribute__((target("avx2"))) (or "avx2,fma"); SACCADE_AVX2_OR picks one
// once, e.g. `static const Fn f = SACCADE_AVX2_OR(LoopAvx2, LoopBaseline);`.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SACCADE_X86_DISPATCH 1
#else
#define SACCADE_X86_DISPATCH 0
#endif

#if SACCADE_X86_DISPATCH
#define SACCADE_AVX2_OR(avx2, baseline) (__builtin_cpu_supports("avx2") ? (avx2) : (baseline))
#define SACCADE_AVX2_FMA_OR(avx2_fma, baseline) \
  (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? (avx2_fma) : (baseline))
#else
// The AVX2 builds do not exist here, so they are not named.
#define SACCADE_AVX2_OR(avx2, baseline) (baseline)
#define SACCADE_AVX2_FMA_OR(avx2_fma, baseline) (baseline)
#endif
