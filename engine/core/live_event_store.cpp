#include "engine/core/live_event_store.h"

#include <sys/mman.h>

#include <cstring>
#include <new>
#include <string>

namespace saccade {

namespace {

void* Reserve(size_t bytes) {
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  return p;
}

}  // namespace

LiveEventStore::LiveEventStore(uint64_t capacity_events) : capacity_(capacity_events) {
  bin_capacity_ = static_cast<uint64_t>(kMaxSpanUs / MsIndexView::kBinUs) + 2;
  events_ = static_cast<Event*>(Reserve(capacity_ * sizeof(Event)));
  // Transparent huge pages: a 2 MiB fault instead of 512 small ones as the events land.
  ::madvise(events_, capacity_ * sizeof(Event), MADV_HUGEPAGE);
  try {
    bins_ = static_cast<uint64_t*>(Reserve(bin_capacity_ * sizeof(uint64_t)));
  } catch (...) {
    ::munmap(events_, capacity_ * sizeof(Event));
    throw;
  }
}

LiveEventStore::~LiveEventStore() {
  ::munmap(events_, capacity_ * sizeof(Event));
  ::munmap(bins_, bin_capacity_ * sizeof(uint64_t));
}

Status LiveEventStore::append(const Event* e, size_t n) {
  if (n == 0) return Status::Ok();
  if (n > capacity_ - written_)
    return Status::Failure("the live buffer is full (" + std::to_string(capacity_) +
                           " events): events after t=" + std::to_string(last_t_) + " us are not kept");
  if (written_ == 0) base_us_ = FloorDiv(e[0].t_us, MsIndexView::kBinUs) * MsIndexView::kBinUs;
  // Check the whole run before storing any of it.
  int64_t prev = last_t_;
  for (size_t i = 0; i < n; ++i) {
    if (e[i].t_us < prev)
      return Status::BadInput("event " + std::to_string(written_ + i) + " at t=" + std::to_string(e[i].t_us) +
                              " us is older than the one before it at t=" + std::to_string(prev) + " us");
    prev = e[i].t_us;
  }
  if (prev - base_us_ >= kMaxSpanUs)
    return Status::BadInput("event at t=" + std::to_string(prev) +
                            " us lies more than 48 h after the first one: is a timestamp corrupt?");
  for (size_t i = 0; i < n; ++i) {
    const uint64_t bin = static_cast<uint64_t>((e[i].t_us - base_us_) / MsIndexView::kBinUs);
    while (bins_written_ <= bin) bins_[bins_written_++] = written_ + i;
  }
  std::memcpy(static_cast<void*>(events_ + written_), e, n * sizeof(Event));
  written_ += n;
  last_t_ = prev;
  count_.store(written_, std::memory_order_release);
  return Status::Ok();
}

MsIndexView LiveEventStore::index(uint64_t count) const {
  MsIndexView v;
  v.total = count;
  if (count == 0) return v;
  v.base_us = base_us_;
  v.first = bins_;
  v.bins = static_cast<uint64_t>((events_[count - 1].t_us - base_us_) / MsIndexView::kBinUs) + 1;
  return v;
}

EventSpan LiveEventStore::span(uint64_t count) const {
  const MsIndexView ix = index(count);
  if (!ix.valid()) return EventSpan(events_, static_cast<size_t>(count));
  return EventSpan(events_, ix, 0, static_cast<size_t>(count));
}

}  // namespace saccade
