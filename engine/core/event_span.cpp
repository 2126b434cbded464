#include "engine/core/event_span.h"

#include <algorithm>

namespace saccade {

namespace {
const Event* LowerBoundIn(const Event* first, const Event* last, int64_t t) {
  return std::lower_bound(first, last, t, [](const Event& e, int64_t v) { return e.t_us < v; });
}
}  // namespace

TimeRange EventSpan::time_range() const {
  if (size_ == 0) return TimeRange();
  return TimeRange(data_[0].t_us, data_[size_ - 1].t_us + 1);
}

size_t EventSpan::lower_bound(int64_t t) const {
  if (size_ == 0) return 0;
  if (!index_.valid()) return static_cast<size_t>(LowerBoundIn(data_, data_ + size_, t) - data_);

  // Find the position in the root array through the index, then clamp to this span.
  const Event* root = data_ - offset_;
  uint64_t abs;
  // t - base_us can overflow int64 for extreme t: compare first, subtract unsigned.
  if (t < index_.base_us) {
    abs = 0;
  } else if (const uint64_t bin = (static_cast<uint64_t>(t) - static_cast<uint64_t>(index_.base_us)) /
                                  MsIndexView::kBinUs;
             bin >= index_.bins) {
    // Everything at or after the last bin: search from its first event to the end.
    const uint64_t tail = index_.bins ? index_.first[index_.bins - 1] : 0;
    abs = static_cast<uint64_t>(LowerBoundIn(root + tail, root + index_.total, t) - root);
  } else {
    const uint64_t lo = index_.first[bin];
    const uint64_t hi = bin + 1 < index_.bins ? index_.first[bin + 1] : index_.total;
    abs = static_cast<uint64_t>(LowerBoundIn(root + lo, root + hi, t) - root);
  }
  if (abs <= offset_) return 0;
  return static_cast<size_t>(std::min<uint64_t>(abs - offset_, size_));
}

EventSpan EventSpan::slice(int64_t t0, int64_t t1) const {
  if (t1 <= t0) return subspan(lower_bound(t0), 0);
  const size_t a = lower_bound(t0);
  const size_t b = std::max(a, lower_bound(t1));
  return subspan(a, b - a);
}

EventSpan EventSpan::subspan(size_t pos, size_t count) const {
  pos = std::min(pos, size_);
  count = std::min(count, size_ - pos);
  EventSpan s = *this;
  s.data_ = data_ + pos;
  s.size_ = count;
  s.offset_ = offset_ + pos;
  return s;
}

EventSpan EventSpan::last_before(int64_t t_end_us, size_t count) const {
  const size_t end = lower_bound(t_end_us);
  const size_t begin = end > count ? end - count : 0;
  return subspan(begin, end - begin);
}

}  // namespace saccade
