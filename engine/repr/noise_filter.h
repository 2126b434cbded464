// Event noise filters for the views (as jAER's and Metavision's viewers offer):
// - background activity (Delbruck 2008): an event passes when one of its eight
//   neighbours had an event within `correlation_us` before it; isolated noise,
//   with no such support, is dropped;
// - refractory: an event closer than `refractory_us` to the last one that
//   passed at its own pixel is dropped (bursts and hot-pixel chatter).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/event_span.h"

namespace saccade::repr {

struct NoiseFilterOptions {
  bool background_activity = false;
  int64_t correlation_us = 2000;
  bool refractory = false;
  int64_t refractory_us = 1000;
  bool any() const { return background_activity || refractory; }
};

// The events of `events` with t_us >= keep_from_us that pass the filters;
// earlier ones only give support (pass the window and the correlation time
// before it). Events outside width x height are dropped.
std::vector<Event> FilterNoise(const EventSpan& events, int64_t keep_from_us, int width, int height,
                               const NoiseFilterOptions& options);

// The same filters, keeping their per-pixel state and output between calls, so
// that filtering every redraw of a view does not allocate (and fault in) two
// sensor-sized maps each time.
class NoiseFilter {
 public:
  // The filtered events, valid until the next call.
  const std::vector<Event>& run(const EventSpan& events, int64_t keep_from_us, int width, int height,
                                const NoiseFilterOptions& options);

 private:
  std::vector<Event> out_;
  std::vector<int64_t> support_, last_;
};

}  // namespace saccade::repr
