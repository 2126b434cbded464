// StreamEncoder: a recording as the bytes of a network stream, in slices.
//  - "aedat4": DV's network framing: the IOHeader (a size-prefixed flatbuffer
//    naming an event, a trigger and an IMU stream), then packets {int32 stream
//    id, int32 size, flatbuffer}; no file magic and no FileDataTable.
//  - "evt2", "evt3": a RAW header, then EVT words, as a RAW file holds them.
#pragma once

#include <memory>
#include <string>

#include "engine/core/status.h"
#include "engine/io/writers.h"

namespace saccade::live {

class StreamEncoder {
 public:
  virtual ~StreamEncoder() = default;
  // The bytes a receiver needs first (sent at the start of every connection).
  virtual std::string header() const = 0;
  // Appends the bytes of one slice (events, triggers, IMU of a time range) to *out.
  virtual Status encode(const io::WriteInput& slice, std::string* out) = 0;
};

// `about` gives geometry and metadata. What a format cannot carry (EVT 2.0's
// 34-bit clock, EVT 3.0's 36-bit one, coordinates beyond 2047) is
// InvalidArgument naming the limit. compression (aedat4): "none" or "lz4".
Result<std::unique_ptr<StreamEncoder>> MakeStreamEncoder(const std::string& format, const io::WriteInput& about,
                                                         int64_t t_last_us, const std::string& compression = "none");

}  // namespace saccade::live
