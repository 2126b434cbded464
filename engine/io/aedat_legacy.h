// What the jAER / cAER AEDAT 2.0 and 3.x readers share: the "#" text header and
// the sensors named in it.
//
// Image frame (one rule for every AEDAT 2.0 chip): jAER shows its chips upright
// with y = 0 at the bottom row, so Saccade's y is (height - 1 - jAER's y) and x is
// jAER's x. jAER's own x is per chip: DVS128 mirrors the address field
// (x = 127 - raw x); the DAVIS chips use the field as is. AEDAT 3.x (libcaer)
// already writes top-left image coordinates and is read unchanged.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/decode_sink.h"
#include "engine/io/recording.h"

namespace saccade::io {

struct AedatTextHeader {
  std::string version;               // "2.0", "3.1", ... (from "#!AER-DATx.y")
  std::vector<std::string> lines;    // the header lines without "#" and line ends
  size_t data_offset = 0;            // first byte after the header
  bool closed = false;               // AEDAT 3.x: "#!END-HEADER" was seen
};

// Reads "#" lines from the start of `data`. AEDAT 2.0 ends the header at the first
// line that does not start with "#"; AEDAT 3.x at "#!END-HEADER".
AedatTextHeader ParseAedatTextHeader(const uint8_t* data, size_t size);

// True if `head` starts with "#!AER-DAT" followed by `major` and a dot.
bool HasAedatMagic(const std::string& head, char major);

enum class JaerLayout { kUnknown, kDvs128, kDavis };

struct JaerChip {
  std::string name;    // the chip named in the header ("DAVIS240C"), "" if none
  int width = 0, height = 0;
  JaerLayout layout = JaerLayout::kUnknown;
};

// The chip of an AEDAT 2.0 header ("# AEChip: eu.seebetter.ini.chips.davis.DAVIS240C")
// or of an AEDAT 3.x source line ("#Source 1: DAVIS346B"). Unknown names give 0 x 0.
JaerChip ChipFromHeader(const AedatTextHeader& h);
// The geometry and layout of a chip name (case-insensitive substring match).
JaerChip ChipFromName(const std::string& name);

// Decodes jAER AEDAT 2.0 records (big-endian int32 address, int32 timestamp)
// in the frame rule above. Stateful across calls (timestamp wraps), so a file
// or a stream can be fed in pieces of whole records.
class Aedat2RecordDecoder {
 public:
  Aedat2RecordDecoder(JaerLayout layout, int width, int height) : layout_(layout), width_(width), height_(height) {}
  // Decodes the whole records of [data, data + n); `file_offset` is data[0]'s byte
  // in the file (for messages). Damage is BadInput naming the byte and record.
  Status decode(const uint8_t* data, size_t n, uint64_t file_offset, EventBatch& batch);

  std::vector<Trigger> triggers;  // special (external) events
  uint64_t aps = 0, imu_words = 0;  // DAVIS words skipped

 private:
  JaerLayout layout_;
  int width_, height_;
  uint64_t records_ = 0;
  int64_t wraps_ = 0, last_t_ = INT64_MIN;
  uint32_t prev_raw_ = 0;
  bool any_ = false;
};

}  // namespace saccade::io
