// The events of a window bucketed by pixel, for fits to the events around a pixel.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/motion/window_events.h"

namespace saccade::motion {

// Per pixel of a ROI, the signed time t_k - t_ref (s) of the event of one polarity
// nearest in time to t_ref and the number of such events: the raw linear time
// surface (repr::BuildLinearTimeSurface). An exact 0 is stored as 1e-10, pixels
// without such an event hold `empty`. The arrays are row-major, roi.width() wide,
// allocated by the caller.
struct NearestTimes {
  int polarity = -1;         // +1 ON, -1 OFF, 0 both
  float empty = 0;
  float* t = nullptr;
  int32_t* count = nullptr;
};

// The nearest times of the events inside roi, by one pass over the events in any order.
void GatherNearestTimes(const WindowEvents& events, const PixelRoi& roi, const NearestTimes& out);

// The events of a window bucketed by their nearest undistorted pixel inside a
// ROI (counting sort), so the events around a pixel are found without a search.
class PixelEventIndex {
 public:
  // With `nearest`, the pass that places the events also gathers each pixel's
  // nearest-in-time event of one polarity into it.
  PixelEventIndex(const WindowEvents& events, const PixelRoi& roi, const NearestTimes* nearest = nullptr);
  // The same for another window, reusing this index's memory (an estimator called per
  // window would otherwise have the kernel map and zero fresh pages every time).
  void Rebuild(const WindowEvents& events, const PixelRoi& roi, const NearestTimes* nearest = nullptr);
  const PixelRoi& roi() const { return roi_; }
  // Times t_k - t_ref (s) of the events at ROI-relative pixel (u, v), in time order.
  const float* begin(int u, int v) const { return times_.data() + start_[cell(u, v)]; }
  const float* end(int u, int v) const { return times_.data() + start_[cell(u, v) + 1]; }
  const float* times() const { return times_.data(); }
  // Index positions of the first events of pixels (u, v), (u + 1, v), ...: the pixels
  // of a row are one run, pixel u + j's events in [starts[j], starts[j + 1]).
  const uint32_t* starts(int u, int v) const { return start_.data() + cell(u, v); }
  // Of the pixels with two events or more, the share whose events span more than
  // `fraction_of_span` of `span_s`: high when several edges cross the same pixels in
  // the window (texture moving a few pixels), low for outlines that pass once.
  double RecrossedShare(double span_s, double fraction_of_span = 0.25) const;

 private:
  template <bool kNearest>
  void BuildByRows(const WindowEvents& events, const NearestTimes* nearest);
  // ROI row v without events: empty cells (and nearest times).
  void FillEmptyRow(int v, uint32_t base, const NearestTimes* nearest);
  size_t cell(int u, int v) const { return static_cast<size_t>(v) * static_cast<size_t>(roi_.width()) + static_cast<size_t>(u); }
  PixelRoi roi_;
  std::vector<uint32_t> start_;
  std::vector<float> times_;
};

}  // namespace saccade::motion
