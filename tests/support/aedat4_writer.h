// Writes AEDAT 4.0 files with chosen streams and compression, for reader tests
// (zstd, frames, damaged packets) beyond what the one real sample covers.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/core/event.h"
#include "engine/io/recording.h"

namespace saccade::test {

struct Aedat4Content {
  int width = 346, height = 260;
  std::vector<std::vector<Event>> event_packets;
  std::vector<std::vector<io::ImuSample>> imu_packets;  // written in g and deg/s as DV does
  std::vector<std::pair<int64_t, cv::Mat>> frames;       // 8-bit grey or BGR
  int compression = 1;                                   // 0 none, 1 LZ4, 3 zstd
};

// Returns the file's bytes.
std::string BuildAedat4(const Aedat4Content& c);

}  // namespace saccade::test
