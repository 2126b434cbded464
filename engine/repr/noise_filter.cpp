#include "engine/repr/noise_filter.h"

#include <limits>

namespace saccade::repr {

std::vector<Event> FilterNoise(const EventSpan& events, int64_t keep_from_us, int width, int height,
                               const NoiseFilterOptions& o) {
  NoiseFilter f;
  return f.run(events, keep_from_us, width, height, o);
}

const std::vector<Event>& NoiseFilter::run(const EventSpan& events, int64_t keep_from_us, int width, int height,
                                           const NoiseFilterOptions& o) {
  out_.clear();
  if (events.empty() || width <= 0 || height <= 0) return out_;
  out_.reserve(events.size());
  // Per pixel, times relative to the first event, as 64-bit (a window can span anything).
  const int64_t base = events.front().t_us;
  constexpr int64_t kNever = std::numeric_limits<int64_t>::min() / 2;
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  // support[p]: the latest time a neighbour of p had an event (Delbruck's filter
  // writes each event's time into its eight neighbours, so the test is one read).
  support_.assign(o.background_activity ? pixels : 0, kNever);
  last_.assign(o.refractory ? pixels : 0, kNever);
  int64_t* support = support_.data();
  int64_t* last = last_.data();
  for (const Event& e : events) {
    if (e.x >= width || e.y >= height) continue;
    const int64_t t = e.t_us - base;
    const size_t p = static_cast<size_t>(e.y) * static_cast<size_t>(width) + e.x;
    bool pass = true;
    if (o.refractory) {
      // The period runs from the last event that passed.
      pass = t - last[p] >= o.refractory_us;
      if (pass) last[p] = t;
    }
    if (o.background_activity) {
      pass = pass && t - support[p] <= o.correlation_us;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = e.x + dx, ny = e.y + dy;
          if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
          support[static_cast<size_t>(ny) * static_cast<size_t>(width) + static_cast<size_t>(nx)] = t;
        }
    }
    if (pass && e.t_us >= keep_from_us) out_.push_back(e);
  }
  return out_;
}

}  // namespace saccade::repr
