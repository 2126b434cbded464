#include "engine/io/raw_header.h"

#include <cstdio>
#include <sstream>
#include <vector>

namespace saccade::io {

namespace {

std::vector<std::string> SplitWords(const std::string& s) {
  std::vector<std::string> w;
  std::istringstream is(s);
  std::string tok;
  while (is >> tok) w.push_back(tok);
  return w;
}

// "EVT3;height=720;width=1280" -> encoding and geometry.
void ParseFormatKey(const std::string& value, RawHeader* h) {
  std::vector<std::string> parts;
  size_t pos = 0;
  while (pos <= value.size()) {
    const size_t semi = value.find(';', pos);
    parts.push_back(value.substr(pos, semi == std::string::npos ? std::string::npos : semi - pos));
    if (semi == std::string::npos) break;
    pos = semi + 1;
  }
  if (parts.empty()) return;
  const std::string& type = parts[0];
  bool legacy = false;
  for (size_t i = 1; i < parts.size(); ++i) {
    const size_t eq = parts[i].find('=');
    if (eq == std::string::npos) continue;
    const std::string k = parts[i].substr(0, eq), v = parts[i].substr(eq + 1);
    if (k == "width") h->width = std::atoi(v.c_str());
    if (k == "height") h->height = std::atoi(v.c_str());
    if (k == "endianness" && v == "legacy") legacy = true;
  }
  if (type == "EVT3") h->encoding = RawEncoding::kEvt3;
  if (type == "EVT2") h->encoding = RawEncoding::kEvt2;
  if (type == "EVT21") h->encoding = legacy ? RawEncoding::kEvt21Legacy : RawEncoding::kEvt21;
}

}  // namespace

const char* RawEncodingName(RawEncoding e) {
  switch (e) {
    case RawEncoding::kEvt2: return "evt2";
    case RawEncoding::kEvt21: return "evt21";
    case RawEncoding::kEvt21Legacy: return "evt21-legacy";
    case RawEncoding::kEvt3: return "evt3";
    case RawEncoding::kUnknown: break;
  }
  return "unknown";
}

RawHeader ParseRawHeader(const uint8_t* data, size_t size) {
  RawHeader h;
  size_t pos = 0;
  while (pos + 1 < size && data[pos] == '%' && data[pos + 1] == ' ') {
    size_t eol = pos;
    while (eol < size && data[eol] != '\n') ++eol;
    const std::string line(reinterpret_cast<const char*>(data) + pos + 2, eol - pos - 2);
    pos = eol < size ? eol + 1 : eol;
    std::vector<std::string> words = SplitWords(line);
    if (words.empty()) continue;
    if (words[0] == "end" && words.size() == 1) {
      h.has_end = true;
      break;
    }
    std::string value;
    for (size_t i = 1; i < words.size(); ++i) value += (i > 1 ? " " : "") + words[i];
    h.keys[words[0]] = value;
  }
  h.data_offset = pos;

  if (auto it = h.keys.find("format"); it != h.keys.end()) ParseFormatKey(it->second, &h);
  if (h.encoding == RawEncoding::kUnknown) {
    if (auto it = h.keys.find("evt"); it != h.keys.end()) {
      if (it->second == "2.0") h.encoding = RawEncoding::kEvt2;
      if (it->second == "2.1") h.encoding = RawEncoding::kEvt21;
      if (it->second == "3.0") h.encoding = RawEncoding::kEvt3;
    }
  }
  if (h.width == 0 || h.height == 0) {
    if (auto it = h.keys.find("geometry"); it != h.keys.end()) {
      int w = 0, hh = 0;
      if (std::sscanf(it->second.c_str(), "%dx%d", &w, &hh) == 2 && w > 0 && hh > 0) {
        h.width = w;
        h.height = hh;
      }
    }
  }
  return h;
}

void RawSensorFromIds(const RawHeader& h, int* width, int* height) {
  *width = *height = 0;
  std::string plugin;
  if (auto it = h.keys.find("plugin_name"); it != h.keys.end()) plugin = it->second;
  int system_id = -1;
  if (auto it = h.keys.find("system_ID"); it != h.keys.end()) system_id = std::atoi(it->second.c_str());
  // Gen4.1 / IMX636 sensors are 1280x720, Gen3 VGA sensors 640x480.
  if (plugin.find("gen41") != std::string::npos || plugin.find("imx636") != std::string::npos ||
      system_id == 48 || system_id == 49) {
    *width = 1280;
    *height = 720;
  } else if (plugin.find("gen3") != std::string::npos || system_id == 21 || system_id == 28) {
    *width = 640;
    *height = 480;
  }
}

std::string FormatRawHeader(const std::map<std::string, std::string>& keys) {
  std::string s;
  for (const auto& [k, v] : keys) s += "% " + k + " " + v + "\n";  // std::map iterates sorted
  s += "% end\n";
  return s;
}

}  // namespace saccade::io
