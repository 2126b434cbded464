#include "engine/io/read_options.h"

#include <cstdio>

#include "engine/io/recording.h"

namespace saccade::io {

const OptionFields<ReadOptions>& ReadOptions::Fields() {
  static const auto f =
      OptionFields<ReadOptions>()
          .add("format", &ReadOptions::format, "reader to use (auto picks by content, then extension)")
          .add("columns", &ReadOptions::columns, "text files: column order, any permutation of t,x,y,p")
          .add_choice("separator", &ReadOptions::separator, {"auto", "comma", "space", "tab"},
                      "text files: field separator")
          .add_choice("header", &ReadOptions::header, {"auto", "yes", "no"}, "text files: first line is a header")
          .add_choice("time_unit", &ReadOptions::time_unit, {"auto", "s", "ms", "us"},
                      "text files: unit of t (auto: fractional = s, integer = us)")
          .add("subpixel", &ReadOptions::subpixel, "keep sub-pixel x, y of float coordinates")
          .add("width", &ReadOptions::width, "px", "sensor width override (0 = from the file)", 0, 65535)
          .add("height", &ReadOptions::height, "px", "sensor height override (0 = from the file)", 0, 65535)
          .add("salvage", &ReadOptions::salvage, "keep what decodes before the first damage");
  return f;
}

Status ReadOptions::Check() const {
  SACCADE_RETURN_IF_ERROR(Fields().CheckRanges(*this));
  if ((width == 0) != (height == 0))
    return Status::InvalidArgument("give both width and height of the sensor, or neither");
  if (!columns.empty()) {
    std::string c = columns;
    int seen[4] = {0, 0, 0, 0};
    size_t n = 0, pos = 0;
    while (pos <= c.size()) {
      const size_t comma = c.find(',', pos);
      const std::string name = c.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      const int k = name == "t" ? 0 : name == "x" ? 1 : name == "y" ? 2 : name == "p" ? 3 : -1;
      if (k < 0) return Status::InvalidArgument("--columns '" + columns + "': '" + name + "' is not one of t, x, y, p");
      if (seen[k]++) return Status::InvalidArgument("--columns '" + columns + "': '" + name + "' appears twice");
      ++n;
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    if (n != 4) return Status::InvalidArgument("--columns '" + columns + "' must name each of t, x, y, p once");
  }
  return Status::Ok();
}

Status ReadOptions::set_size(const std::string& wxh) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(wxh.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0 || w > kMaxSensorSide ||
      h > kMaxSensorSide)
    return Status::InvalidArgument("--size '" + wxh + "' must be WIDTHxHEIGHT in pixels, each at most " +
                                   std::to_string(kMaxSensorSide) + ", e.g. 640x480");
  width = w;
  height = h;
  return Status::Ok();
}

std::string ReadOptions::decode_key() const {
  return format + "|" + columns + "|" + separator + "|" + header + "|" + time_unit + "|" + (subpixel ? "1" : "0") +
         "|" + std::to_string(width) + "x" + std::to_string(height) + "|" + (salvage ? "1" : "0");
}

}  // namespace saccade::io
