#include "engine/core/ms_index.h"

namespace saccade {

bool MsIndexBuilder::add_slow(int64_t t, uint64_t position) {
  if (bins_.empty()) {
    base_us_ = FloorDiv(t, MsIndexView::kBinUs) * MsIndexView::kBinUs;
    first_t_us_ = t;
  } else if (t - first_t_us_ > kMaxSpanUs) {
    return false;
  }
  const uint64_t bin = static_cast<uint64_t>((t - base_us_) / MsIndexView::kBinUs);
  while (bins_.size() <= bin) bins_.push_back(position);
  next_bin_us_ = base_us_ + static_cast<int64_t>(bins_.size()) * MsIndexView::kBinUs;
  return true;
}

Status MsIndexBuilder::SpanTooLong(uint64_t position, int64_t t, int64_t first) {
  return Status::BadInput("event " + std::to_string(position) + " at t=" + std::to_string(t) + " us lies " +
                          std::to_string((t - first) / 3'600'000'000LL) +
                          " h after the first event: recordings spanning more than 48 h are not supported "
                          "(is a timestamp corrupt?)");
}

}  // namespace saccade
