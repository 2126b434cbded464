// Files the benchmarks share: a scratch folder of this run (removed at exit) and
// the 100 M event EVT 2.0 recording (5 s of a 1280x720 sensor at 20 M events/s)
// that the I/O and workstation benchmarks open through the native cache.
#pragma once

#include <cstddef>
#include <string>

namespace saccade::bench {

// A folder under the system's temporary directory, one per process.
const std::string& TempDir();

constexpr size_t kBigEvents = 100'000'000;
constexpr long long kBigSpanUs = 5'000'000;

// Written on first use (about 400 MB, in pieces to bound memory).
const std::string& BigRaw();

}  // namespace saccade::bench
