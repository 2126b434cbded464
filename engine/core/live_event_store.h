// LiveEventStore: the events of a recording that is still arriving (a growing
// file, a network stream). One writer appends; any number of readers view the
// part published so far, on any thread, while the writer goes on. The storage
// never moves: events and the per-millisecond index live in address space
// reserved up front (anonymous, MAP_NORESERVE: pages are only backed as they are
// written), so a span taken of the published part stays valid for the store's
// life. Publication is one release store of the count; a reader's acquire load
// of it sees every event and index entry before it.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "engine/core/event.h"
#include "engine/core/event_span.h"
#include "engine/core/status.h"

namespace saccade {

class LiveEventStore {
 public:
  // Default room: 2^30 events (16 GiB of address space, 54 min at 300 k events/ms)
  // and the index of 48 hours.
  static constexpr uint64_t kDefaultCapacity = uint64_t{1} << 30;
  static constexpr int64_t kMaxSpanUs = 48LL * 3600 * 1000 * 1000;

  // Throws std::bad_alloc when the address space cannot be reserved.
  explicit LiveEventStore(uint64_t capacity_events = kDefaultCapacity);
  ~LiveEventStore();
  LiveEventStore(const LiveEventStore&) = delete;
  LiveEventStore& operator=(const LiveEventStore&) = delete;

  // Writer side (one thread). Appends a time-sorted run that continues the
  // stored one; an older event, a span beyond 48 h or a full store fails with
  // what happened and stores nothing of the run.
  Status append(const Event* e, size_t n);

  // Reader side (any thread).
  uint64_t count() const { return count_.load(std::memory_order_acquire); }
  uint64_t capacity() const { return capacity_; }
  const Event* data() const { return events_; }
  // The index over the first `count` published events.
  MsIndexView index(uint64_t count) const;
  EventSpan span(uint64_t count) const;

 private:
  Event* events_ = nullptr;
  uint64_t* bins_ = nullptr;
  uint64_t capacity_ = 0;
  uint64_t bin_capacity_ = 0;
  // Writer's own state (not read by readers).
  uint64_t written_ = 0;
  uint64_t bins_written_ = 0;
  int64_t last_t_ = INT64_MIN;
  // Set before the first publication, constant after.
  int64_t base_us_ = 0;
  std::atomic<uint64_t> count_{0};
};

}  // namespace saccade
