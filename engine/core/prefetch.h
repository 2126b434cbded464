// Cache-line prefetch hints for loops whose next data is known but not in a
// pattern the hardware prefetcher follows (the rows of scattered image tiles).
// A hint changes no result, only when the memory arrives.
#pragma once

#include <cstddef>
#include <cstdint>

namespace saccade {

constexpr size_t kCacheLine = 64;

// Asks for the cache lines of [p, p + bytes), to be read (for_write = false) or written.
inline void PrefetchBytes(const void* p, size_t bytes, bool for_write = false) {
  if (bytes == 0) return;
  const uintptr_t begin = reinterpret_cast<uintptr_t>(p) & ~uintptr_t{kCacheLine - 1};
  const uintptr_t end = reinterpret_cast<uintptr_t>(p) + bytes;
  for (uintptr_t a = begin; a < end; a += kCacheLine) {
    if (for_write)
      __builtin_prefetch(reinterpret_cast<const void*>(a), 1);
    else
      __builtin_prefetch(reinterpret_cast<const void*>(a), 0);
  }
}

// Pixels [x0, x1) of a row of T starting at `row`.
template <typename T>
inline void PrefetchPixels(const T* row, int x0, int x1, bool for_write = false) {
  if (x1 > x0) PrefetchBytes(row + x0, static_cast<size_t>(x1 - x0) * sizeof(T), for_write);
}

}  // namespace saccade
