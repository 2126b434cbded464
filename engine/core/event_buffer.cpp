#include "engine/core/event_buffer.h"

#include <string>

namespace saccade {

namespace {
// The per-ms index holds one entry per millisecond of the recording's span, so a
// bogus timestamp far in the future would allocate without bound. 48 hours is
// far beyond any recording (173 M entries, 1.4 GB of index).
constexpr int64_t kMaxSpanUs = 48LL * 3600 * 1000 * 1000;

Status SpanTooLong(size_t i, int64_t t, int64_t first) {
  return Status::BadInput("event " + std::to_string(i) + " at t=" + std::to_string(t) + " us lies " +
                          std::to_string((t - first) / 3'600'000'000LL) +
                          " h after the first event: recordings spanning more than 48 h are not supported "
                          "(is a timestamp corrupt?)");
}
}  // namespace

Result<EventBuffer> EventBuffer::FromVector(std::vector<Event> events) {
  EventBuffer b;
  for (size_t i = 1; i < events.size(); ++i) {
    if (events[i].t_us < events[i - 1].t_us) {
      return Status::BadInput("event " + std::to_string(i) + " at t=" +
                              std::to_string(events[i].t_us) + " us is older than event " +
                              std::to_string(i - 1) + " at t=" + std::to_string(events[i - 1].t_us) +
                              " us: events must be time-sorted");
    }
  }
  if (!events.empty() && events.back().t_us - events.front().t_us > kMaxSpanUs)
    return SpanTooLong(events.size() - 1, events.back().t_us, events.front().t_us);
  if (!events.empty()) {
    b.base_us_ = FloorDiv(events.front().t_us, MsIndexView::kBinUs) * MsIndexView::kBinUs;
    const int64_t last_bin = (events.back().t_us - b.base_us_) / MsIndexView::kBinUs;
    b.first_in_bin_.resize(static_cast<size_t>(last_bin) + 1);
    size_t i = 0;
    for (int64_t k = 0; k <= last_bin; ++k) {
      const int64_t bin_start = b.base_us_ + k * MsIndexView::kBinUs;
      while (i < events.size() && events[i].t_us < bin_start) ++i;
      b.first_in_bin_[static_cast<size_t>(k)] = i;
    }
  }
  b.events_ = std::move(events);
  return b;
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
  b.base_us_ = index_base_us;
  return b;
}

void EventBuffer::reserve(size_t n) {
  SACCADE_CHECK_MSG(!mapped_, "a mapped EventBuffer is read-only");
  events_.reserve(n);
}

Status EventBuffer::append(const Event& e) {
  SACCADE_CHECK_MSG(!mapped_, "a mapped EventBuffer is read-only");
  if (events_.empty()) {
    base_us_ = FloorDiv(e.t_us, MsIndexView::kBinUs) * MsIndexView::kBinUs;
  } else if (e.t_us < events_.back().t_us) {
    return Status::BadInput("event " + std::to_string(events_.size()) + " at t=" +
                            std::to_string(e.t_us) + " us is older than event " +
                            std::to_string(events_.size() - 1) + " at t=" +
                            std::to_string(events_.back().t_us) + " us: events must be time-sorted");
  }
  if (!events_.empty() && e.t_us - events_.front().t_us > kMaxSpanUs)
    return SpanTooLong(events_.size(), e.t_us, events_.front().t_us);
  const uint64_t bin = static_cast<uint64_t>((e.t_us - base_us_) / MsIndexView::kBinUs);
  while (first_in_bin_.size() <= bin) first_in_bin_.push_back(events_.size());
  events_.push_back(e);
  return Status::Ok();
}

Status EventBuffer::append(const Event* events, size_t n) {
  for (size_t i = 0; i < n; ++i) SACCADE_RETURN_IF_ERROR(append(events[i]));
  return Status::Ok();
}

void EventBuffer::clear() {
  *this = EventBuffer();
}

const Event* EventBuffer::data() const { return mapped_ ? mapped_events_ : events_.data(); }

MsIndexView EventBuffer::index() const {
  MsIndexView v;
  v.base_us = base_us_;
  v.total = count();
  if (mapped_) {
    v.first = mapped_index_;
    v.bins = mapped_bins_;
  } else {
    v.first = first_in_bin_.data();
    v.bins = first_in_bin_.size();
  }
  return v;
}

EventSpan EventBuffer::span() const {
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
  if (mapped_) return mapped_count_ * sizeof(Event) + mapped_bins_ * sizeof(uint64_t);
  return events_.capacity() * sizeof(Event) + first_in_bin_.capacity() * sizeof(uint64_t);
}

}  // namespace saccade
