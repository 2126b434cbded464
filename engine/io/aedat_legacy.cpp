#include "engine/io/aedat_legacy.h"

#include <algorithm>
#include <cctype>
#include <cstring>

namespace saccade::io {

AedatTextHeader ParseAedatTextHeader(const uint8_t* data, size_t size) {
  AedatTextHeader h;
  size_t pos = 0;
  while (pos < size && data[pos] == '#') {
    const auto* nl = static_cast<const uint8_t*>(std::memchr(data + pos, '\n', size - pos));
    if (!nl) break;  // an unterminated line is not header
    const size_t end = static_cast<size_t>(nl - data);
    std::string line(reinterpret_cast<const char*>(data) + pos + 1, end - pos - 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = end + 1;
    if (h.lines.empty() && line.rfind("!AER-DAT", 0) == 0) h.version = line.substr(8);
    h.lines.push_back(line);
    if (line == "!END-HEADER") {
      h.closed = true;
      break;
    }
  }
  h.data_offset = pos;
  return h;
}

bool HasAedatMagic(const std::string& head, char major) {
  return head.size() >= 11 && head.compare(0, 9, "#!AER-DAT") == 0 && head[9] == major && head[10] == '.';
}

JaerChip ChipFromName(const std::string& name) {
  std::string n = name;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  struct Known {
    const char* key;
    int w, h;
    JaerLayout layout;
  };
  // Longer names first where one contains another.
  static const Known kKnown[] = {
      {"dvs128", 128, 128, JaerLayout::kDvs128},   {"davis346", 346, 260, JaerLayout::kDavis},
      {"davis240", 240, 180, JaerLayout::kDavis},  {"davis640", 640, 480, JaerLayout::kDavis},
      {"davis208", 208, 192, JaerLayout::kDavis},  {"davis128", 128, 128, JaerLayout::kDavis},
      {"dvxplorer", 640, 480, JaerLayout::kDavis},
  };
  JaerChip c;
  c.name = name;
  for (const Known& k : kKnown)
    if (n.find(k.key) != std::string::npos) {
      c.width = k.w, c.height = k.h, c.layout = k.layout;
      break;
    }
  return c;
}

JaerChip ChipFromHeader(const AedatTextHeader& h) {
  // AEDAT 2.0 names its chip class, AEDAT 3.x its sources; jAER's preferences
  // XML further down a 2.0 header is not looked at.
  const char* key = h.version.rfind("2.", 0) == 0 || h.version.rfind("1.", 0) == 0 ? "AEChip:" : "Source ";
  for (const std::string& line : h.lines) {
    std::string name;
    {
      const size_t k = line.find(key);
      if (k == std::string::npos || k > 2) continue;
      std::string rest = line.substr(k + std::strlen(key));
      if (std::strcmp(key, "Source ") == 0) {  // "Source 1: DAVIS240C"
        const size_t colon = rest.find(':');
        if (colon == std::string::npos) continue;
        rest = rest.substr(colon + 1);
      }
      const size_t b = rest.find_first_not_of(" \t");
      if (b == std::string::npos) continue;
      rest = rest.substr(b);
      const size_t e = rest.find_last_not_of(" \t");
      name = rest.substr(0, e + 1);
      // "eu.seebetter.ini.chips.davis.DAVIS240C" -> "DAVIS240C"
      const size_t dot = name.rfind('.');
      if (dot != std::string::npos && dot + 1 < name.size()) name = name.substr(dot + 1);
    }
    if (!name.empty()) return ChipFromName(name);
  }
  return {};
}

}  // namespace saccade::io
