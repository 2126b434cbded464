#include "engine/core/event_buffer.h"

#include <string>

namespace saccade {


Result<EventBuffer> EventBuffer::FromVector(std::vector<Event> events) {
  EventBuffer b;
  for (size_t i = 0; i < events.size(); ++i) {
    if (i > 0 && events[i].t_us < events[i - 1].t_us) return b.OutOfOrder(i, events[i].t_us, events[i - 1].t_us);
    if (!b.index_.add(events[i].t_us, i)) return MsIndexBuilder::SpanTooLong(i, events[i].t_us, events[0].t_us);
  }
  b.events_.reserve(events.size());
  b.events_.append(events.data(), events.size());
  return b;
}

Status EventBuffer::OutOfOrder(size_t i, int64_t t, int64_t t_prev) {
  return Status::BadInput("event " + std::to_string(i) + " at t=" + std::to_string(t) +
                          " us is older than event " + std::to_string(i - 1) + " at t=" +
                          std::to_string(t_prev) + " us: events must be time-sorted");
}

Result<EventBuffer> EventBuffer::Map(std::shared_ptr<const MappedFile> file, size_t events_offset,
                                     uint64_t count, size_t index_offset, uint64_t bins,
                                     int64_t index_base_us) {
  SACCADE_CHECK(file != nullptr);
  const uint64_t ev_bytes = count * sizeof(Event);
  const uint64_t ix_bytes = bins * sizeof(uint64_t);
  if (events_offset % alignof(Event) != 0 || index_offset % alignof(uint64_t) != 0)
    return Status::BadInput(file->path() + ": misaligned event or index section");
  if (events_offset > file->size() || ev_bytes > file->size() - events_offset ||
      index_offset > file->size() || ix_bytes > file->size() - index_offset) {
    return Status::BadInput(file->path() + ": event or index section runs past the end of the file (" +
                            std::to_string(file->size()) + " bytes)");
  }
  EventBuffer b;
  b.mapped_ = std::move(file);
  b.mapped_events_ = reinterpret_cast<const Event*>(b.mapped_->data() + events_offset);
  b.mapped_index_ = reinterpret_cast<const uint64_t*>(b.mapped_->data() + index_offset);
  b.mapped_count_ = count;
  b.mapped_bins_ = bins;
  b.mapped_base_us_ = index_base_us;
  return b;
}

EventBuffer EventBuffer::Live(std::shared_ptr<const LiveEventStore> store) {
  SACCADE_CHECK(store != nullptr);
  EventBuffer b;
  b.live_ = std::move(store);
  return b;
}

void EventBuffer::reserve(size_t n) {
  SACCADE_CHECK_MSG(!mapped_ && !live_, "a mapped or live EventBuffer is read-only");
  events_.reserve(n);
}

Status EventBuffer::append(const Event& e) {
  SACCADE_CHECK_MSG(!mapped_ && !live_, "a mapped or live EventBuffer is read-only");
  if (!events_.empty() && e.t_us < events_.back().t_us) return OutOfOrder(events_.size(), e.t_us, events_.back().t_us);
  if (!index_.add(e.t_us, events_.size())) return MsIndexBuilder::SpanTooLong(events_.size(), e.t_us, index_.first_t_us());
  events_.push_back(e);
  return Status::Ok();
}

Status EventBuffer::append(const Event* events, size_t n) {
  SACCADE_CHECK_MSG(!mapped_ && !live_, "a mapped or live EventBuffer is read-only");
  // Check the whole run first, then copy it in one go; on a bad event, what came
  // before it is kept (as one-by-one appending would).
  const size_t base = events_.size();
  int64_t prev = base ? events_.back().t_us : INT64_MIN;
  for (size_t i = 0; i < n; ++i) {
    const int64_t t = events[i].t_us;
    Status bad;
    if (t < prev) bad = OutOfOrder(base + i, t, prev);
    else if (!index_.add(t, base + i)) bad = MsIndexBuilder::SpanTooLong(base + i, t, index_.first_t_us());
    if (!bad.ok()) {
      events_.append(events, i);
      return bad;
    }
    prev = t;
  }
  events_.append(events, n);
  return Status::Ok();
}

void EventBuffer::clear() {
  *this = EventBuffer();
}

const Event* EventBuffer::data() const { return live_ ? live_->data() : mapped_ ? mapped_events_ : events_.data(); }

MsIndexView EventBuffer::index() const {
  if (live_) return live_->index(live_->count());
  MsIndexView v;
  v.total = count();
  if (mapped_) {
    v.base_us = mapped_base_us_;
    v.first = mapped_index_;
    v.bins = mapped_bins_;
  } else {
    v.base_us = index_.base_us();
    v.first = index_.bins().data();
    v.bins = index_.bins().size();
  }
  return v;
}

EventSpan EventBuffer::span() const {
  if (live_) return live_->span(live_->count());
  const MsIndexView ix = index();
  if (!ix.valid()) return EventSpan(data(), size());
  return EventSpan(data(), ix, 0, size());
}

uint64_t EventBuffer::events_in_bin(uint64_t k) const {
  const MsIndexView ix = index();
  if (k >= ix.bins) return 0;
  const uint64_t end = k + 1 < ix.bins ? ix.first[k + 1] : ix.total;
  return end - ix.first[k];
}

size_t EventBuffer::storage_bytes() const {
  if (live_) return live_->count() * sizeof(Event);
  if (mapped_) return mapped_count_ * sizeof(Event) + mapped_bins_ * sizeof(uint64_t);
  return events_.capacity() * sizeof(Event) + index_.bins().capacity() * sizeof(uint64_t);
}

}  // namespace saccade
