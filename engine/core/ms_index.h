// Builds the per-millisecond index (MsIndexView) of a time-sorted event stream
// while the events go by, for heap buffers and for the native cache writer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/event_span.h"
#include "engine/core/status.h"

namespace saccade {

class MsIndexBuilder {
 public:
  // The index holds one entry per millisecond of the recording's span, so a bogus
  // timestamp far in the future would allocate without bound. 48 hours is far
  // beyond any recording (173 M entries, 1.4 GB of index).
  static constexpr int64_t kMaxSpanUs = 48LL * 3600 * 1000 * 1000;

  // Registers the event at `position` (its index in the stream) with time t_us.
  // Times must not decrease (the caller checks order). Returns false, and records
  // nothing, if t_us lies more than kMaxSpanUs after the first event.
  bool add(int64_t t_us, uint64_t position) {
    if (t_us < next_bin_us_) return true;  // same bin as the previous event: the common case
    return add_slow(t_us, position);
  }

  bool empty() const { return bins_.empty(); }
  int64_t base_us() const { return base_us_; }
  int64_t first_t_us() const { return first_t_us_; }
  const std::vector<uint64_t>& bins() const { return bins_; }
  std::vector<uint64_t>& mutable_bins() { return bins_; }
  void clear() { *this = MsIndexBuilder(); }

  // The message for an event rejected by add().
  static Status SpanTooLong(uint64_t position, int64_t t_us, int64_t first_t_us);

 private:
  bool add_slow(int64_t t_us, uint64_t position);

  std::vector<uint64_t> bins_;
  int64_t base_us_ = 0;
  int64_t first_t_us_ = 0;
  int64_t next_bin_us_ = INT64_MIN;  // start of the bin after the last one created
};

}  // namespace saccade
