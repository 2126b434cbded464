// EventSpan: a non-owning, time-sorted view of events, and the per-millisecond
// time index that makes slicing long recordings O(1).
//
// A span never owns or copies events: whoever owns the storage (an EventBuffer,
// a memory-mapped cache) must outlive every span made from it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "engine/core/event.h"
#include "engine/core/time_range.h"

namespace saccade {

// Index of a time-sorted event array in 1 ms bins. first[k] is the position of the
// first event with t_us >= base_us + k * kBinUs, for k in [0, bins). Positions are
// 64-bit so recordings past 4 G events index correctly. Non-owning.
struct MsIndexView {
  static constexpr int64_t kBinUs = 1000;
  int64_t base_us = 0;             // start of bin 0, a multiple of kBinUs
  const uint64_t* first = nullptr;  // bins entries
  uint64_t bins = 0;
  uint64_t total = 0;              // number of events in the indexed array

  bool valid() const { return first != nullptr && bins > 0; }
};

// Floor division for possibly negative timestamps.
inline int64_t FloorDiv(int64_t a, int64_t b) {
  const int64_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

class EventSpan {
 public:
  EventSpan() = default;
  // A view of `size` events at `data`, which must be sorted by t_us. Slicing is a
  // binary search.
  EventSpan(const Event* data, size_t size) : data_(data), size_(size) {}
  // A view of events [offset, offset + size) of an indexed array: slicing uses the index.
  EventSpan(const Event* root, const MsIndexView& index, size_t offset, size_t size)
      : data_(root + offset), size_(size), index_(index), offset_(offset) {}

  const Event* data() const { return data_; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const Event* begin() const { return data_; }
  const Event* end() const { return data_ + size_; }
  const Event& operator[](size_t i) const { return data_[i]; }
  const Event& front() const { return data_[0]; }
  const Event& back() const { return data_[size_ - 1]; }
  bool indexed() const { return index_.valid(); }

  // [first event's time, last event's time + 1); empty for an empty span.
  TimeRange time_range() const;

  // Position (relative to this span) of the first event with t_us >= t_us_value.
  size_t lower_bound(int64_t t_us_value) const;

  // Events with t0_us <= t_us < t1_us. Empty when t1_us <= t0_us or the range lies
  // outside the span. Copies nothing; O(1) on an indexed span (a binary search
  // inside one millisecond), O(log n) otherwise.
  EventSpan slice(int64_t t0_us, int64_t t1_us) const;
  EventSpan slice(const TimeRange& r) const { return slice(r.begin_us, r.end_us); }

  // Events [pos, pos + count) clamped to the span.
  EventSpan subspan(size_t pos, size_t count) const;

  // The `count` most recent events with t_us < t_end_us (fewer if the span holds fewer).
  EventSpan last_before(int64_t t_end_us, size_t count) const;

 private:
  const Event* data_ = nullptr;
  size_t size_ = 0;
  MsIndexView index_;   // index of the root array, if any
  size_t offset_ = 0;   // position of data_ in the indexed root array
};

}  // namespace saccade
