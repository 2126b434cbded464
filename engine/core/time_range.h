// Half-open time interval [begin_us, end_us) in microseconds.
#pragma once

#include <algorithm>
#include <cstdint>

namespace saccade {

struct TimeRange {
  int64_t begin_us = 0;  // first microsecond inside the range
  int64_t end_us = 0;    // first microsecond after the range

  TimeRange() = default;
  constexpr TimeRange(int64_t b, int64_t e) : begin_us(b), end_us(e) {}

  constexpr int64_t duration_us() const { return end_us > begin_us ? end_us - begin_us : 0; }
  constexpr bool empty() const { return end_us <= begin_us; }
  constexpr bool contains(int64_t t_us) const { return t_us >= begin_us && t_us < end_us; }
  constexpr bool overlaps(const TimeRange& o) const {
    return begin_us < o.end_us && o.begin_us < end_us;
  }
  // Intersection; empty (begin == end) when the ranges do not overlap.
  TimeRange intersect(const TimeRange& o) const {
    const int64_t b = std::max(begin_us, o.begin_us);
    const int64_t e = std::min(end_us, o.end_us);
    return e > b ? TimeRange(b, e) : TimeRange(b, b);
  }
  int64_t clamp(int64_t t_us) const {
    return std::clamp(t_us, begin_us, std::max(begin_us, end_us - 1));
  }
  friend bool operator==(const TimeRange& a, const TimeRange& b) {
    return a.begin_us == b.begin_us && a.end_us == b.end_us;
  }
};

// |a - b| without overflow, for timestamps anywhere in int64 (imported data
// can hold any value).
constexpr uint64_t TimeDistanceUs(int64_t a, int64_t b) {
  return a >= b ? static_cast<uint64_t>(a) - static_cast<uint64_t>(b)
                : static_cast<uint64_t>(b) - static_cast<uint64_t>(a);
}

// t + d, clamped to the int64 range instead of overflowing (times, ids).
inline int64_t SaturatingAdd(int64_t t, int64_t d) {
  int64_t r = 0;
  if (!__builtin_add_overflow(t, d, &r)) return r;
  return d > 0 ? INT64_MAX : INT64_MIN;
}

// a * b, clamped to the int64 range instead of overflowing.
inline int64_t SaturatingMul(int64_t a, int64_t b) {
  int64_t r = 0;
  if (!__builtin_mul_overflow(a, b, &r)) return r;
  return (a < 0) != (b < 0) ? INT64_MIN : INT64_MAX;
}

}  // namespace saccade
