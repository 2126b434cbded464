// Options that say how to read a recording: every saccade-cli subcommand that
// takes an INPUT accepts them (--format, --columns, --size, ...).
#pragma once

#include <string>

#include "engine/core/options.h"

namespace saccade::io {

struct ReadOptions {
  std::string format = "auto";     // reader to use; "auto" picks by content, then extension
  std::string columns = "";        // text files: order of t,x,y,p (e.g. "x,y,p,t"); "" = from header or t,x,y,p
  std::string separator = "auto";  // text files: auto, comma, space, tab
  std::string header = "auto";     // text files: auto (a first line with letters is a header), yes, no
  std::string time_unit = "auto";  // text files: auto (fractional t = s, integer t = us), s, ms, us
  bool subpixel = false;           // text/npy files with float x, y: keep sub-pixel positions too
  int width = 0;                   // sensor width override, pixels (0 = from the file)
  int height = 0;                  // sensor height override, pixels (0 = from the file)
  bool salvage = false;            // keep what decodes before the first damage instead of failing

  static const OptionFields<ReadOptions>& Fields();
  Status Check() const;
  // Parses "WIDTHxHEIGHT" into width/height.
  Status set_size(const std::string& wxh);
  // A stable string of the fields that change what gets decoded (cache key).
  std::string decode_key() const;
};

}  // namespace saccade::io
