// Synthetic event streams for tests and benchmarks, deterministic from a seed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/event.h"

namespace saccade::test {

// `count` events with uniformly random pixels on a width x height sensor and
// timestamps spread evenly (with jitter, never decreasing) over [t0_us, t1_us).
std::vector<Event> RandomEvents(size_t count, int width, int height, int64_t t0_us, int64_t t1_us,
                                unsigned seed);

}  // namespace saccade::test
