#include "tests/support/generators.h"

#include <algorithm>
#include <random>

namespace saccade::test {

std::vector<Event> RandomEvents(size_t count, int width, int height, int64_t t0_us, int64_t t1_us,
                                unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<Event> ev(count);
  const double span = static_cast<double>(t1_us - t0_us);
  for (size_t i = 0; i < count; ++i) {
    const double u = (static_cast<double>(i) + std::uniform_real_distribution<double>(0, 1)(rng)) / count;
    ev[i].t_us = t0_us + static_cast<int64_t>(u * span);
    ev[i].x = static_cast<uint16_t>(rng() % width);
    ev[i].y = static_cast<uint16_t>(rng() % height);
    ev[i].polarity = static_cast<int8_t>(rng() & 1);
  }
  // Jitter can reorder neighbours that round to the same microsecond bin edge: keep sorted.
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t_us < b.t_us; });
  return ev;
}

}  // namespace saccade::test
