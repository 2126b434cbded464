// The per-pixel parts of the event simulator that its whole-frame and tiled
// steps share: the log of a run of pixels, and the events of a run of pixels
// over one step between two renders.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/event.h"

namespace saccade::sim {

// Sorts by time, then row, column and polarity: a total order.
void SortEvents(std::vector<Event>* events);

// d[x] = log(eps + max(0, s[x])), x < n.
void LogSpan(const float* s, float* d, int n, float eps);

// Pixels [x0, x1) of row y, between renders at t_us0 (log a) and t_us1 (log b):
// the row's pointers are indexed by x.
struct StepSpan {
  const float* a;
  const float* b;
  float* ref;           // log intensity at each pixel's last event, updated
  const float* c_pos;
  const float* c_neg;
  int64_t* last_us;     // each pixel's last event time, updated
  int y, x0, x1;
  int64_t t_us0, t_us1, refractory_us;
};

// Appends the span's events to `out`, in pixel order; `crossing` has room for x1 flags.
void SpanEvents(const StepSpan& s, uint8_t* crossing, std::vector<Event>* out);

}  // namespace saccade::sim
