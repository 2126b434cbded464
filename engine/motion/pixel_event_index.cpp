#include "engine/motion/pixel_event_index.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

double PixelEventIndex::RecrossedShare(double span_s, double fraction_of_span) const {
  const float limit = static_cast<float>(span_s * fraction_of_span);
  size_t multi = 0, spread = 0;
  for (size_t c = 0; c + 1 < start_.size(); ++c) {
    const uint32_t b = start_[c], e = start_[c + 1];
    if (e - b < 2) continue;
    ++multi;
    spread += times_[e - 1] - times_[b] > limit;  // times are in order within a pixel
  }
  return multi ? static_cast<double>(spread) / static_cast<double>(multi) : 0.0;
}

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

PixelEventIndex::PixelEventIndex(const WindowEvents& ev, const PixelRoi& roi, const NearestTimes* nearest) {
  Rebuild(ev, roi, nearest);
}

void PixelEventIndex::Rebuild(const WindowEvents& ev, const PixelRoi& roi, const NearestTimes* nearest) {
  roi_ = roi;
  const int w = std::max(0, roi.width()), h = std::max(0, roi.height());
  const uint32_t cells = static_cast<uint32_t>(w) * static_cast<uint32_t>(h);
  const size_t n = ev.size();
  // Time order inside each pixel comes for free from events in recording order, or
  // sorted by row and in recording order within a row (as MakeWindow leaves them).
  // Order violations flagged rather than branched on, so the loop vectorises; flags
  // or-ed into bytes need no widening of the comparisons (counting them did).
  uint8_t earlier = 0, row_back = 0, earlier_in_row = 0;
  const float* dt = ev.dt.data();
  const int16_t* row = ev.row.data();
  for (size_t i = 1; i < n; ++i) {
    const uint8_t e = dt[i] > dt[i - 1];  // dt = t_ref - t_k: an earlier event than the last
    earlier |= e;
    row_back |= static_cast<uint8_t>(row[i] < row[i - 1]);
    earlier_in_row |= static_cast<uint8_t>(e & (row[i] == row[i - 1]));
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
  // Each image row's events are one run in time order (found by a binary search, the
  // rows being sorted): a counting sort by column per run, whose counters stay in L1
  // and whose output is one contiguous stretch. The run is cut at t_ref and each part
  // into two segments, each with its own counters, placed in one interleaved loop:
  // events of a pixel often come in a row, and one counter per pixel would make each
  // wait for the last one's increment. The segments' outputs per pixel follow one
  // another, so each pixel's events stay in time order. Events outside the ROI's
  // columns go to a spare slot.
  //
  // The nearest time to t_ref of a pixel's selected events is the latest before t_ref
  // or the earliest from it on (t_k - t_ref, nondecreasing in time, has a falling
  // magnitude before t_ref and a rising one after). So the segments before t_ref are
  // placed forwards and the ones after it backwards (filling each pixel's range from
  // its end, which leaves the same order), and every selected event simply stores its
  // time in its segment's cell: the last store of each is the one wanted, with no
  // load or comparison per event. The counts of selected events come from the count
  // pass, which counts them in slots of their own.
  constexpr int kSeg = 4;  // two before t_ref (placed forwards), two after (backwards)
  const int w = roi_.width(), h = roi_.height();
  const size_t n = ev.size();
  const size_t slots = static_cast<size_t>(w) + 1;
  // Count slots: 2u (events not selected) and 2u + 1 (selected), the spare at 2w.
  const size_t count_slots = kNearest ? 2 * slots : slots;
  start_.resize(static_cast<size_t>(w) * static_cast<size_t>(h) + 1);
  times_.resize(n);
  // Counters and last times are reset as they are read, so each row finds them clear.
  std::vector<uint32_t> counts(kSeg * count_slots, 0u), pos(kSeg * slots);
  // Per segment, the time last stored for each slot (NaN: none).
  const float none = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> seg_t(kNearest ? kSeg * slots : 0, none);
  const int16_t* col = ev.col.data();
  const int16_t* row = ev.row.data();
  const float* dt = ev.dt.data();
  const int8_t* pol = ev.polarity.data();
  const int x0 = roi_.x0;
  const int want = kNearest ? nearest->polarity : 0;
  const float empty = kNearest ? nearest->empty : 0.0f;
  float* seg_tp = seg_t.data();
  uint32_t* cntp = counts.data();
  uint32_t* posp = pos.data();
  float* times = times_.data();
  const auto slot = [&](size_t k) -> uint32_t {
    const int u = col[k] - x0;
    return ((col[k] >= 0) & (static_cast<unsigned>(u) < static_cast<unsigned>(w)))
               ? static_cast<uint32_t>(u)
               : static_cast<uint32_t>(w);
  };
  const auto selected = [&](size_t k) -> uint32_t {
    return static_cast<uint32_t>((want == 0) | (pol[k] == want));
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
    // dt = t_ref - t_k falls along the run: the events before t_ref are those with dt > 0.
    const size_t split = static_cast<size_t>(std::partition_point(dt + i, dt + j, [](float d) { return d > 0; }) - dt);
    const size_t half_pre = (split - i) / 2, half_post = (j - split) / 2;
    // Segment q's events: [first[q], first[q] + len[q]); 0 and 1 forwards, 2 and 3 backwards.
    const size_t first[kSeg] = {i, i + half_pre, split, split + half_post};
    const size_t len[kSeg] = {half_pre, split - i - half_pre, half_post, j - split - half_post};
    const size_t common = std::min({len[0], len[1], len[2], len[3]});
    const size_t longest = std::max({len[0], len[1], len[2], len[3]});
    // The k-th event of segment q in its placing order.
    const auto at = [&](int q, size_t k) { return q < 2 ? first[q] + k : first[q] + len[q] - 1 - k; };
    const auto each = [&](auto&& f) {
      for (size_t k = 0; k < common; ++k)
        for (int q = 0; q < kSeg; ++q) f(q, at(q, k));
      for (size_t k = common; k < longest; ++k)
        for (int q = 0; q < kSeg; ++q)
          if (k < len[q]) f(q, at(q, k));
    };
    if constexpr (kNearest)
      each([&](int q, size_t k) { ++cntp[static_cast<size_t>(q) * count_slots + 2 * slot(k) + selected(k)]; });
    else
      each([&](int q, size_t k) { ++cntp[static_cast<size_t>(q) * count_slots + slot(k)]; });
    // Each segment's range per slot; the spare slot's after the row's end. Forward
    // segments fill from their range's start, backward ones from its end. The running
    // position takes one add per slot (the slot's total), so the chain is short.
    uint32_t* row_start = start_.data() + static_cast<size_t>(v) * static_cast<size_t>(w);
    const size_t o = static_cast<size_t>(v) * static_cast<size_t>(w);
    int32_t* chosen_out = kNearest ? nearest->count + o : nullptr;
    uint32_t p = base;
    const auto range = [&](size_t u) {
      uint32_t nq[kSeg];
      uint32_t chosen = 0;
      for (int q = 0; q < kSeg; ++q) {
        if constexpr (kNearest) {
          uint32_t* c = cntp + static_cast<size_t>(q) * count_slots + 2 * u;
          nq[q] = c[0] + c[1];
          chosen += c[1];
          c[0] = c[1] = 0;
        } else {
          nq[q] = cntp[static_cast<size_t>(q) * count_slots + u];
          cntp[static_cast<size_t>(q) * count_slots + u] = 0;
        }
      }
      posp[u] = p;
      posp[slots + u] = p + nq[0];
      posp[2 * slots + u] = p + nq[0] + nq[1] + nq[2];
      posp[3 * slots + u] = p + nq[0] + nq[1] + nq[2] + nq[3];
      const uint32_t from = p;
      p += nq[0] + nq[1] + nq[2] + nq[3];
      return std::pair{from, chosen};
    };
    for (size_t u = 0; u < static_cast<size_t>(w); ++u) {
      const auto [from, chosen] = range(u);
      row_start[u] = from;
      if constexpr (kNearest) chosen_out[u] = static_cast<int32_t>(chosen);
    }
    base = p;
    range(static_cast<size_t>(w));
    // Events outside the columns are written past the row's end, where the next
    // row overwrites them (and the final resize drops them).
    if constexpr (kNearest) {
      each([&](int q, size_t k) {
        const uint32_t u = slot(k);
        const size_t c = static_cast<size_t>(q) * slots + u;
        const uint32_t at_pos = q < 2 ? posp[c]++ : --posp[c];
        const float t = -dt[k];  // t_k - t_ref
        times[at_pos] = t;
        // A selected event's time goes to its cell, any other to the segment's spare.
        seg_tp[static_cast<size_t>(q) * slots + (selected(k) ? u : static_cast<uint32_t>(w))] =
            (t == 0.0f) ? 1e-10f : t;
      });
      // Per pixel: the latest time before t_ref (segment 1's, else 0's) against the
      // earliest after it (segment 2's, else 3's); the earlier one wins a tie, as in one
      // pass in time order. An exact 0 was stored as 1e-10, after t_ref. Selects only.
      float *s0 = seg_tp, *s1 = seg_tp + slots, *s2 = seg_tp + 2 * slots, *s3 = seg_tp + 3 * slots;
      float* t_out = nearest->t + o;
      size_t u = 0;
#if defined(__SSE2__)
      const auto select = [](__m128 m, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); };
      const __m128 magnitude = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff)), vempty = _mm_set1_ps(empty);
      for (; u + 4 <= static_cast<size_t>(w); u += 4) {
        const __m128 b1 = _mm_loadu_ps(s1 + u), a2 = _mm_loadu_ps(s2 + u);
        const __m128 before = select(_mm_cmpord_ps(b1, b1), b1, _mm_loadu_ps(s0 + u));
        const __m128 after = select(_mm_cmpord_ps(a2, a2), a2, _mm_loadu_ps(s3 + u));
        const __m128 nearer = _mm_cmplt_ps(_mm_and_ps(after, magnitude), _mm_and_ps(before, magnitude));
        const __m128 take_after =
            _mm_and_ps(_mm_cmpord_ps(after, after), _mm_or_ps(_mm_cmpunord_ps(before, before), nearer));
        const __m128 t = select(take_after, after, before);
        _mm_storeu_ps(t_out + u, select(_mm_cmpord_ps(t, t), t, vempty));
        const __m128 vnone = _mm_set1_ps(none);
        _mm_storeu_ps(s0 + u, vnone);
        _mm_storeu_ps(s1 + u, vnone);
        _mm_storeu_ps(s2 + u, vnone);
        _mm_storeu_ps(s3 + u, vnone);
      }
#endif
      for (; u < static_cast<size_t>(w); ++u) {
        const float before = (s1[u] == s1[u]) ? s1[u] : s0[u];
        const float after = (s2[u] == s2[u]) ? s2[u] : s3[u];
        const bool take_after = (after == after) & (!(before == before) | (std::fabs(after) < std::fabs(before)));
        const float t = take_after ? after : before;
        t_out[u] = (t == t) ? t : empty;
        s0[u] = s1[u] = s2[u] = s3[u] = none;
      }
    } else {
      each([&](int q, size_t k) {
        const size_t c = static_cast<size_t>(q) * slots + slot(k);
        times[q < 2 ? posp[c]++ : --posp[c]] = -dt[k];
      });
    }
  }
  start_.back() = base;
  times_.resize(base);
}

}  // namespace saccade::motion
