// Decoding of AEDAT 4.0 packets one at a time, shared by the file reader and the
// network stream (DV's framing: the same packets after the IOHeader).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/aedat4_format.h"
#include "engine/io/decode_sink.h"
#include "engine/io/recording.h"

namespace saccade::io {

class Aedat4PacketDecoder {
 public:
  // Events are read from `event_stream` (the first EVTS stream) and checked
  // against width x height (0: unchecked).
  Aedat4PacketDecoder(const Aedat4Header* header, int event_stream, int width, int height)
      : header_(header), event_stream_(event_stream), width_(width), height_(height) {}

  // Decodes one packet body (still compressed). `header_offset` is where its 8-byte
  // packet header lies, for messages. Events go to `batch`; triggers and IMU
  // samples are collected below. A packet of a stream the header does not list
  // is skipped.
  Status decode(int stream_id, const uint8_t* body, size_t n, uint64_t header_offset, EventBatch& batch);

  std::vector<Trigger> triggers;
  std::vector<ImuSample> imu;
  uint64_t frames = 0;
  std::map<int, uint64_t> packets;  // per stream id

 private:
  const Aedat4Header* header_;
  int event_stream_;
  int width_, height_;
  int64_t last_t_ = INT64_MIN;
  std::vector<uint8_t> buf_;
};

}  // namespace saccade::io
