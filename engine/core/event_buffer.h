// EventBuffer: owner of a time-sorted event array and its per-millisecond index,
// held either in memory (built by appending; see EventStore) or in a memory-mapped file (the
// native cache). Spans made by span() view it without copying and must not
// outlive it; appending may reallocate heap storage and invalidates earlier spans.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/event_span.h"
#include "engine/core/event_store.h"
#include "engine/core/live_event_store.h"
#include "engine/core/mapped_file.h"
#include "engine/core/ms_index.h"
#include "engine/core/status.h"

namespace saccade {

class EventBuffer {
 public:
  EventBuffer() = default;
  EventBuffer(EventBuffer&&) = default;
  EventBuffer& operator=(EventBuffer&&) = default;
  EventBuffer(const EventBuffer&) = delete;
  EventBuffer& operator=(const EventBuffer&) = delete;

  // Builds a heap buffer from events that must already be time-sorted; the first
  // out-of-order event is reported as for append().
  static Result<EventBuffer> FromVector(std::vector<Event> events);

  // Views events and index stored in `file` (no copy). `events_offset` and
  // `index_offset` are byte offsets into the mapping; the caller has validated them.
  static Result<EventBuffer> Map(std::shared_ptr<const MappedFile> file, size_t events_offset,
                                 uint64_t count, size_t index_offset, uint64_t bins,
                                 int64_t index_base_us);

  // Views the events of a live store published so far; count() and span() follow
  // it as it grows (read-only here: the store's writer appends).
  static EventBuffer Live(std::shared_ptr<const LiveEventStore> store);

  void reserve(size_t n);
  // Appends one event. Rejects (and does not store) an event older than the last one,
  // naming its index and both timestamps. Mapped buffers are read-only.
  Status append(const Event& e);
  // Appends a sorted run of events; stops at the first out-of-order one.
  Status append(const Event* events, size_t n);
  void clear();

  size_t size() const { return static_cast<size_t>(count()); }
  uint64_t count() const { return live_ ? live_->count() : mapped_ ? mapped_count_ : events_.size(); }
  bool empty() const { return count() == 0; }
  bool is_mapped() const { return mapped_ != nullptr; }
  bool is_live() const { return live_ != nullptr; }
  const std::shared_ptr<const LiveEventStore>& live_store() const { return live_; }
  const Event* data() const;
  TimeRange time_range() const { return span().time_range(); }

  // The whole buffer as an indexed span.
  EventSpan span() const;
  EventSpan slice(int64_t t0_us, int64_t t1_us) const { return span().slice(t0_us, t1_us); }

  // The per-millisecond index (for the cache writer and the timeline's rate overview).
  MsIndexView index() const;
  // Number of events in millisecond bin k (k in [0, index().bins)).
  uint64_t events_in_bin(uint64_t k) const;

  // Bytes of storage in use (heap or mapped).
  size_t storage_bytes() const;

  // The message for event i, older than event i - 1 (every check of order says it so).
  static Status OutOfOrder(size_t i, int64_t t, int64_t t_prev);

 private:

  EventStore events_;
  MsIndexBuilder index_;  // heap index, grown while appending

  std::shared_ptr<const LiveEventStore> live_;
  std::shared_ptr<const MappedFile> mapped_;
  const Event* mapped_events_ = nullptr;
  const uint64_t* mapped_index_ = nullptr;
  uint64_t mapped_count_ = 0;
  uint64_t mapped_bins_ = 0;
  int64_t mapped_base_us_ = 0;
};

}  // namespace saccade
