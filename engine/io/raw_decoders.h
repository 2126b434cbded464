// Decoders of Prophesee's EVT 2.0, EVT 2.1 and EVT 3.0 word streams (layouts in
// docs/FORMATS.md, after OpenEB's public decoders). Stateful: feed consecutive
// chunks of the payload; each call decodes whole words only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/decode_sink.h"
#include "engine/io/raw_header.h"
#include "engine/io/read_options.h"
#include "engine/io/recording.h"

namespace saccade::io {

class RawDecoder {
 public:
  virtual ~RawDecoder() = default;
  // Decodes the whole words of [data, data + n) into `batch`. `file_offset` is the
  // position of data[0] in the file, used in messages. On damage (a word type the
  // encoding does not define, a coordinate outside the sensor, time going
  // backwards) returns BadInput naming the byte offset; the events before the
  // damaged word are already in `batch`.
  virtual Status decode(const uint8_t* data, size_t n, uint64_t file_offset, EventBatch& batch) = 0;
  virtual size_t word_bytes() const = 0;

  // External trigger events seen so far.
  std::vector<Trigger> triggers;
  // Words that carried no CD event and were skipped (IMU, monitoring, padding).
  uint64_t skipped_words = 0;
  // EVT3 TIME_HIGH words that stepped back a little and were ignored.
  uint64_t time_high_glitches = 0;
};

// The encoding, geometry and metadata of a RAW file's header, as the RAW reader
// takes them (options first, then the header, then the sensor ids, then each
// encoding's documented default with a warning). BadInput when no encoding is known.
Status RawInfoFromHeader(const RawHeader& h, const ReadOptions& opts, const std::string& path, RawEncoding* encoding,
                         SourceInfo* info);

// width/height bound the coordinates (0 disables the check).
// `time_high_restarts_low` (EVT 3.0 only): see Evt3Decoder; true for files whose
// header names Saccade as their generator.
std::unique_ptr<RawDecoder> MakeRawDecoder(RawEncoding encoding, int width, int height,
                                           bool time_high_restarts_low = false);

}  // namespace saccade::io
