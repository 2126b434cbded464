// StreamDecoder: decodes an event recording that arrives in pieces (a file that
// another program is still writing, a network stream). Bytes are fed as they
// come; whole records (RAW words, AEDAT 2.0 records, AEDAT 4.0 packets, CSV
// lines) are decoded at once and a partial one waits for the rest. The formats
// are the readers' own (the same decoders), so a stream decodes to exactly the
// events a reader gives for the finished file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/decode_sink.h"
#include "engine/io/read_options.h"
#include "engine/io/recording.h"

namespace saccade::live {

class StreamDecoder {
 public:
  virtual ~StreamDecoder() = default;

  // Appends `n` bytes and decodes every whole record now available into `sink`
  // (events, then the triggers and IMU samples those records carried). Damage is
  // BadInput naming the stream's byte offset; what came before is in the sink.
  Status feed(const uint8_t* data, size_t n, io::DecodeSink& sink);
  // The stream ended. Bytes still waiting (a record cut short) are reported as
  // BadInput with their offset; Ok when the stream ended on a record boundary.
  Status finish();

  // Whether the header has been read (info() holds format and geometry).
  bool ready() const { return ready_; }
  const io::SourceInfo& info() const { return info_; }
  // Bytes of the stream decoded so far, and bytes waiting for the rest of a record.
  uint64_t consumed() const { return consumed_; }
  size_t waiting() const { return buf_.size() - start_; }

 protected:
  // Reads the header from the front of [d, d + n); sets ready_ and info_ and
  // *used when it is complete, leaves *used 0 while more bytes are needed.
  virtual Status header(const uint8_t* d, size_t n, bool at_end, size_t* used) = 0;
  // Decodes whole records of [d, d + n) at stream offset `offset`; *used: bytes taken.
  virtual Status body(const uint8_t* d, size_t n, uint64_t offset, size_t* used, io::EventBatch& batch,
                      std::vector<io::Trigger>* triggers, std::vector<io::ImuSample>* imu) = 0;
  // The name in messages (path or URL).
  std::string name_;
  io::ReadOptions opts_;
  io::SourceInfo info_;
  bool ready_ = false;

 private:
  std::vector<uint8_t> buf_;
  std::unique_ptr<io::EventBatch> batch_;
  size_t start_ = 0;
  uint64_t consumed_ = 0;
};

// The formats a stream may carry: "raw" (EVT 2.0 / 2.1 / 3.0 words after an
// optional "% " header; without one, opts.format names the encoding), "aedat4"
// (a file from its magic, or DV's network framing: the IOHeader then packets),
// "aedat2" (jAER), "csv" (t,x,y,p lines; the sensor size from opts).
// Picks one from the first bytes (at least 16, or all there is at the end);
// opts.format forces one. Says what it saw when nothing matches.
Result<std::unique_ptr<StreamDecoder>> MakeStreamDecoder(const std::string& head, const io::ReadOptions& opts,
                                                         const std::string& name);

// Bytes MakeStreamDecoder wants before it decides.
inline constexpr size_t kStreamSniffBytes = 16;

}  // namespace saccade::live
