#include "engine/repr/noise_filter.h"

#include <gtest/gtest.h>

#include <vector>

namespace saccade::repr {
namespace {

std::vector<int64_t> Times(const std::vector<Event>& v) {
  std::vector<int64_t> t;
  for (const Event& e : v) t.push_back(e.t_us);
  return t;
}

// Delbruck's background-activity filter: only an event with a neighbour's event
// at most 2 ms before it passes; the earlier events of the span give support
// without being returned.
TEST(NoiseFilterTest, BackgroundActivityKeepsEventsWithRecentNeighbours) {
  const std::vector<Event> ev = {Event(0, 5, 5, 1), Event(500, 5, 6, 1), Event(10000, 1, 1, 0),
                                 Event(10500, 8, 8, 1), Event(13000, 5, 7, 0), Event(13100, 5, 7, 0)};
  NoiseFilterOptions o;
  o.background_activity = true;
  o.correlation_us = 2000;
  const EventSpan span(ev.data(), ev.size());
  // (5,5) has no support; (5,6) has (5,5)'s 500 us before; (1,1) and (8,8) are
  // alone; (5,7) at 13 ms is 12.5 ms after (5,6); the same pixel again is not its own support.
  EXPECT_EQ(Times(FilterNoise(span, 0, 10, 10, o)), (std::vector<int64_t>{500}));
  EXPECT_TRUE(FilterNoise(span, 600, 10, 10, o).empty());
  // A longer correlation time lets (5,7) through on (5,6)'s support.
  o.correlation_us = 20000;
  EXPECT_EQ(Times(FilterNoise(span, 0, 10, 10, o)), (std::vector<int64_t>{500, 13000, 13100}));
}

// The refractory filter drops events within 1 ms of the last one that passed at the same pixel.
TEST(NoiseFilterTest, RefractoryPeriodRunsFromTheLastPassedEvent) {
  const std::vector<Event> ev = {Event(0, 3, 3, 1), Event(300, 3, 3, 1), Event(900, 3, 3, 0), Event(950, 4, 3, 1),
                                 Event(1200, 3, 3, 1), Event(2300, 3, 3, 1), Event(2400, 12, 3, 1)};
  NoiseFilterOptions o;
  o.refractory = true;
  o.refractory_us = 1000;
  EXPECT_EQ(Times(FilterNoise(EventSpan(ev.data(), ev.size()), 0, 10, 10, o)),
            (std::vector<int64_t>{0, 950, 1200, 2300}));  // (12, 3) is outside the 10 x 10 sensor
  EXPECT_FALSE(o.background_activity);
  EXPECT_TRUE(o.any());
}

}  // namespace
}  // namespace saccade::repr
