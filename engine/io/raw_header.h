// Prophesee RAW text header: "% key value" lines, with or without "% end".
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "engine/core/status.h"

namespace saccade::io {

enum class RawEncoding { kUnknown, kEvt2, kEvt21, kEvt21Legacy, kEvt3 };

const char* RawEncodingName(RawEncoding e);  // "evt2", "evt21", "evt21-legacy", "evt3"

struct RawHeader {
  std::map<std::string, std::string> keys;  // a repeated key keeps the last value
  size_t data_offset = 0;                   // first byte of the binary payload
  bool has_end = false;                     // header closed by "% end"
  RawEncoding encoding = RawEncoding::kUnknown;
  int width = 0, height = 0;  // from `format` or `geometry`; 0 if absent
};

// Parses the header at the start of `data`. Lines are read while the next two
// bytes are "% "; "% end" closes the header. Never fails: a file without a header
// has data_offset 0 and no keys.
RawHeader ParseRawHeader(const uint8_t* data, size_t size);

// Geometry known from the plugin name or system ID (0x0 if not known).
void RawSensorFromIds(const RawHeader& h, int* width, int* height);

// Writes a header in OpenEB's form (keys sorted, then "% end").
std::string FormatRawHeader(const std::map<std::string, std::string>& keys);

}  // namespace saccade::io
