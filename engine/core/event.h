// The event record every stream of the engine is made of.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace saccade {

// One change-detection event. 16 bytes, trivially copyable, so a recording is one
// contiguous array that can be memory-mapped from the native cache as it is.
struct Event {
  int64_t t_us = 0;      // timestamp, microseconds
  uint16_t x = 0;        // column, pixels
  uint16_t y = 0;        // row, pixels
  int8_t polarity = 0;   // 1 = ON (brighter), 0 = OFF (darker)
  uint8_t pad_[3] = {0, 0, 0};  // always zero: keeps files and hashes deterministic

  Event() = default;
  constexpr Event(int64_t t, uint16_t x_, uint16_t y_, int8_t p) : t_us(t), x(x_), y(y_), polarity(p) {}

  friend bool operator==(const Event& a, const Event& b) {
    return a.t_us == b.t_us && a.x == b.x && a.y == b.y && a.polarity == b.polarity;
  }
  friend bool operator!=(const Event& a, const Event& b) { return !(a == b); }
};

static_assert(sizeof(Event) == 16, "Event must stay 16 bytes: the cache format depends on it");
static_assert(std::is_trivially_copyable<Event>::value, "Event must be trivially copyable");

// The index of the first of e[0..n) older than the event before it (the one
// before e[0] has time `prev`), or n when the batch keeps time order. Blocks are
// compared without a branch per event; only a block out of order is looked into.
inline size_t FirstOutOfOrder(const Event* e, size_t n, int64_t prev) {
  constexpr size_t kBlock = 64;
  size_t i = 0;
  for (; i + kBlock <= n; i += kBlock) {
    bool back = e[i].t_us < prev;
    for (size_t k = 1; k < kBlock; ++k) back |= e[i + k].t_us < e[i + k - 1].t_us;
    if (back) break;
    prev = e[i + kBlock - 1].t_us;
  }
  for (; i < n; prev = e[i].t_us, ++i)
    if (e[i].t_us < prev) return i;
  return n;
}

}  // namespace saccade
