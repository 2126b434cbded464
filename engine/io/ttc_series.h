// A time-to-collision series: the simulator's gt/ttc.csv, or saccade-cli ttc's
// output read back (columns t_us and ttc_s, found by name; "inf" allowed, an
// empty ttc_s, an estimate that could not be made, reads as NaN).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::io {

struct TtcSeries {
  std::vector<int64_t> t_us;
  std::vector<double> ttc_s;
};

Result<TtcSeries> ReadTtcCsv(const std::string& path);

}  // namespace saccade::io
