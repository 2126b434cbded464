// Copies of a few cache lines (a tile's row of pixels), done inline: at such sizes the
// call into the C library's memmove, which std::copy makes, took longer than the copy
// in the tiled simulator's loops, which make millions of them.
#pragma once

#include <cstddef>
#include <cstring>
#include <type_traits>

namespace saccade {

// to[k] = from[k], k < n; the ranges do not overlap.
template <typename T>
inline void CopySmall(const T* __restrict from, size_t n, T* __restrict to) {
  static_assert(std::is_trivially_copyable_v<T>);
  constexpr size_t kChunk = 32 / sizeof(T) > 0 ? 32 / sizeof(T) : 1;  // 32 bytes a step
  // The empty asm hides the index from the optimiser, which would otherwise see the
  // loops as one copy and call memmove for it again.
  size_t k = 0;
  for (; k + kChunk <= n; k += kChunk) {
    std::memcpy(to + k, from + k, kChunk * sizeof(T));
    __asm__("" : "+r"(k));
  }
  for (; k < n; ++k) {
    std::memcpy(to + k, from + k, sizeof(T));
    __asm__("" : "+r"(k));
  }
}

}  // namespace saccade
