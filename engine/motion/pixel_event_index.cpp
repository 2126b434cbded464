#include "engine/motion/pixel_event_index.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace saccade::motion {

namespace {

// One event's update of its pixel's nearest time and count: no data-dependent
// branch (polarities and "nearer in time" are random, and a mispredicted branch
// per event costs more than the rest of the update).
inline void UpdateNearest(float* t_cell, int32_t* count_cell, float dt, int8_t polarity, int want) {
  float t = -dt;  // t_k - t_ref
  t = (t == 0.0f) ? 1e-10f : t;
  const float current = *t_cell;
  const int32_t count = *count_cell;
  const uint32_t keep = static_cast<uint32_t>((want == 0) | (polarity == want));
  const uint32_t nearer = keep & static_cast<uint32_t>((count == 0) | (std::fabs(t) < std::fabs(current)));
  // The choice by a bit mask: written as a select, the compiler branches.
  uint32_t new_bits, old_bits;
  std::memcpy(&new_bits, &t, sizeof t);
  std::memcpy(&old_bits, &current, sizeof current);
  const uint32_t m = 0u - nearer;
  const uint32_t bits = (new_bits & m) | (old_bits & ~m);
  std::memcpy(t_cell, &bits, sizeof bits);
  *count_cell = count + static_cast<int32_t>(keep);
}

// The ROI-relative cell of an event's pixel, row-major, or `outside` for an event
// outside the ROI (or the image), without a branch.
inline uint32_t CellOf(int16_t col, int16_t row, const PixelRoi& roi, int w, int h, uint32_t outside) {
  const int u = col - roi.x0, v = row - roi.y0;
  const bool in = (col >= 0) & (row >= 0) & (static_cast<unsigned>(u) < static_cast<unsigned>(w)) &
                  (static_cast<unsigned>(v) < static_cast<unsigned>(h));
  return in ? static_cast<uint32_t>(v) * static_cast<uint32_t>(w) + static_cast<uint32_t>(u) : outside;
}

}  // namespace

void GatherNearestTimes(const WindowEvents& ev, const PixelRoi& roi, const NearestTimes& out) {
  const int w = std::max(0, roi.width()), h = std::max(0, roi.height());
  const size_t cells = static_cast<size_t>(w) * static_cast<size_t>(h);
  std::fill_n(out.t, cells, out.empty);
  std::fill_n(out.count, cells, 0);
  float spare_t = out.empty;  // events outside the ROI update a spare cell
  int32_t spare_count = 0;
  // Local pointers: the stores into the cells could otherwise alias the vectors'.
  const int16_t* col = ev.col.data();
  const int16_t* row = ev.row.data();
  const int8_t* pol = ev.polarity.data();
  const float* dt = ev.dt.data();
  float* t_out = out.t;
  int32_t* count_out = out.count;
  const int want = out.polarity;
  const uint32_t outside = static_cast<uint32_t>(cells);
  for (size_t i = 0, n = ev.size(); i < n; ++i) {
    const uint32_t c = CellOf(col[i], row[i], roi, w, h, outside);
    const bool in = c != outside;
    UpdateNearest(in ? t_out + c : &spare_t, in ? count_out + c : &spare_count, dt[i], pol[i], want);
  }
}

PixelEventIndex::PixelEventIndex(const WindowEvents& ev, const PixelRoi& roi, const NearestTimes* nearest)
    : roi_(roi) {
  const int w = std::max(0, roi.width()), h = std::max(0, roi.height());
  const uint32_t cells = static_cast<uint32_t>(w) * static_cast<uint32_t>(h);
  const size_t n = ev.size();
  // Time order inside each pixel comes for free from events in recording order, or
  // sorted by row and in recording order within a row (as MakeWindow leaves them).
  // Order violations counted rather than branched on, so the loop vectorises.
  size_t earlier = 0, row_back = 0, earlier_in_row = 0;
  const float* dt = ev.dt.data();
  const int16_t* row = ev.row.data();
  for (size_t i = 1; i < n; ++i) {
    const bool e = dt[i] > dt[i - 1];  // dt = t_ref - t_k: an earlier event than the last
    earlier += e;
    row_back += row[i] < row[i - 1];
    earlier_in_row += e & (row[i] == row[i - 1]);
  }
  const bool by_time = earlier == 0, by_row_then_time = row_back == 0 && earlier_in_row == 0;
  if (by_row_then_time && n > 0) {
    if (nearest) BuildByRows<true>(ev, nearest);
    else BuildByRows<false>(ev, nullptr);
    return;
  }
  if (nearest) GatherNearestTimes(ev, roi, *nearest);
  // Any order: one counting sort over the whole ROI. Events outside it go to a
  // spare cell past the end; no data-dependent branches.
  const auto cell_of = [&](size_t i) { return CellOf(ev.col[i], ev.row[i], roi, w, h, cells); };
  start_.assign(static_cast<size_t>(cells) + 2, 0);
  for (size_t i = 0; i < n; ++i) ++start_[cell_of(i) + 1];
  for (uint32_t c = 0; c <= cells; ++c) start_[c + 1] += start_[c];
  times_.resize(start_[cells]);
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t k = fill[cell_of(i)]++;
    if (k < times_.size()) times_[k] = -ev.dt[i];
  }
  if (!by_time)
    for (uint32_t c = 0; c < cells; ++c) std::sort(times_.data() + start_[c], times_.data() + start_[c + 1]);
  start_.pop_back();
}

void PixelEventIndex::FillEmptyRow(int v, uint32_t base, const NearestTimes* nearest) {
  const size_t w = static_cast<size_t>(roi_.width()), o = static_cast<size_t>(v) * w;
  std::fill_n(start_.begin() + static_cast<ptrdiff_t>(o), w, base);
  if (nearest) {
    std::fill_n(nearest->t + o, w, nearest->empty);
    std::fill_n(nearest->count + o, w, 0);
  }
}

template <bool kNearest>
void PixelEventIndex::BuildByRows(const WindowEvents& ev, const NearestTimes* nearest) {
  // Each image row's events are one run (found by a binary search, the rows being
  // sorted): a counting sort by column per run, whose counters stay in L1 and whose
  // output is one contiguous stretch. A run is cut into four segments, each with
  // its own counters, placed in one interleaved loop: events of a pixel often come
  // in a row, and one counter per pixel would make each wait for the last one's
  // increment; the segments' outputs per pixel follow one another, so each pixel's
  // events stay in time order. Events outside the ROI's columns go to a spare slot.
  constexpr int kSeg = 4;
  const int w = roi_.width(), h = roi_.height();
  const size_t n = ev.size();
  const size_t slots = static_cast<size_t>(w) + 1;
  start_.resize(static_cast<size_t>(w) * static_cast<size_t>(h) + 1);
  times_.resize(n);
  std::vector<uint32_t> pos(kSeg * slots);
  // Per segment, the row's nearest times and counts (merged per pixel at the row's end).
  std::vector<float> seg_t(kNearest ? kSeg * slots : 0);
  std::vector<int32_t> seg_count(kNearest ? kSeg * slots : 0);
  const int16_t* col = ev.col.data();
  const int16_t* row = ev.row.data();
  const float* dt = ev.dt.data();
  const int8_t* pol = ev.polarity.data();
  const int x0 = roi_.x0;
  const int want = kNearest ? nearest->polarity : 0;
  const float empty = kNearest ? nearest->empty : 0.0f;
  float* seg_tp = seg_t.data();
  int32_t* seg_cp = seg_count.data();
  uint32_t* posp = pos.data();
  float* times = times_.data();
  const auto slot = [&](size_t k) -> uint32_t {
    const int u = col[k] - x0;
    return ((col[k] >= 0) & (static_cast<unsigned>(u) < static_cast<unsigned>(w)))
               ? static_cast<uint32_t>(u)
               : static_cast<uint32_t>(w);
  };
  uint32_t base = 0;
  for (int v = 0; v < h; ++v) {
    const int r = roi_.y0 + v;
    const size_t i = static_cast<size_t>(std::lower_bound(row, row + n, r) - row);
    const size_t j = static_cast<size_t>(std::upper_bound(row + i, row + n, r) - row);
    if (r < 0 || r > 32767 || i == j) {
      FillEmptyRow(v, base, nearest);
      continue;
    }
    const size_t len = j - i, seg = len / kSeg;
    size_t first[kSeg];
    for (int q = 0; q < kSeg; ++q) first[q] = i + static_cast<size_t>(q) * seg;
    // Counts per segment and slot (the last segment takes the remainder).
    std::fill(pos.begin(), pos.end(), 0u);
    for (size_t k = 0; k < seg; ++k)
      for (int q = 0; q < kSeg; ++q) ++pos[static_cast<size_t>(q) * slots + slot(first[q] + k)];
    for (size_t k = first[kSeg - 1] + seg; k < j; ++k) ++pos[(kSeg - 1) * slots + slot(k)];
    // Each segment's first position per slot; the spare slot's after the row's end.
    uint32_t* row_start = start_.data() + static_cast<size_t>(v) * static_cast<size_t>(w);
    uint32_t p = base;
    for (size_t u = 0; u < slots; ++u) {
      if (u < static_cast<size_t>(w)) row_start[u] = p;
      if (u == static_cast<size_t>(w)) base = p;
      for (int q = 0; q < kSeg; ++q) {
        uint32_t& c = pos[static_cast<size_t>(q) * slots + u];
        const uint32_t count = c;
        c = p;
        p += count;
      }
    }
    // Events outside the columns are written past the row's end, where the next
    // row overwrites them (and the final resize drops them).
    if constexpr (kNearest) {
      std::fill(seg_t.begin(), seg_t.end(), empty);
      std::fill(seg_count.begin(), seg_count.end(), 0);
    }
    const auto place = [&](int q, size_t k) {
      const size_t c = static_cast<size_t>(q) * slots + slot(k);
      times[posp[c]++] = -dt[k];
      if constexpr (kNearest) UpdateNearest(seg_tp + c, seg_cp + c, dt[k], pol[k], want);
    };
    for (size_t k = 0; k < seg; ++k)
      for (int q = 0; q < kSeg; ++q) place(q, first[q] + k);
    for (size_t k = first[kSeg - 1] + seg; k < j; ++k) place(kSeg - 1, k);
    if constexpr (kNearest) {
      // The earliest segment's nearest time wins a tie, as in one pass in time order.
      const size_t o = static_cast<size_t>(v) * static_cast<size_t>(w);
      for (size_t u = 0; u < static_cast<size_t>(w); ++u) {
        float t = empty;
        int32_t count = 0;
        for (int q = 0; q < kSeg; ++q) {
          const float tq = seg_tp[static_cast<size_t>(q) * slots + u];
          const int32_t cq = seg_cp[static_cast<size_t>(q) * slots + u];
          t = (cq > 0) & ((count == 0) | (std::fabs(tq) < std::fabs(t))) ? tq : t;
          count += cq;
        }
        nearest->t[o + u] = t;
        nearest->count[o + u] = count;
      }
    }
  }
  start_.back() = base;
  times_.resize(base);
}

}  // namespace saccade::motion
