#include "engine/core/opencv_text.h"

#include <cctype>
#include <cstdint>
#include <fstream>

namespace saccade {

Result<std::string> ReadCheckedOpenCvText(const std::string& path, int max_dim, size_t max_bytes, const std::string& what) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return Status::NotFound("cannot open " + path);
  const std::streamoff size = f.tellg();
  if (size < 0) return Status::IoError("cannot read " + path);
  if (static_cast<uint64_t>(size) > max_bytes)
    return Status::InvalidArgument(path + ": larger than " + std::to_string(max_bytes >> 10) + " KiB, not a " + what);
  f.seekg(0);
  std::string text(static_cast<size_t>(size), '\0');
  f.read(text.data(), size);
  text.resize(static_cast<size_t>(f.gcount()));
  if (text.size() > max_bytes)
    return Status::InvalidArgument(path + ": larger than " + std::to_string(max_bytes >> 10) + " KiB, not a " + what);
  const size_t max_digits = std::to_string(max_dim).size();
  for (const char* key : {"rows", "cols"}) {
    for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 4)) {
      size_t q = at + 4;
      while (q < text.size() && (text[q] == ' ' || text[q] == '\t')) ++q;
      if (q >= text.size() || text[q] != ':') continue;  // a longer word, not the key
      ++q;
      while (q < text.size() && (text[q] == ' ' || text[q] == '\t')) ++q;
      size_t digits = 0;
      long value = 0;
      while (q + digits < text.size() && std::isdigit(static_cast<unsigned char>(text[q + digits])) && digits < max_digits)
        value = value * 10 + (text[q + digits++] - '0');
      if (digits == 0 || value > max_dim ||
          (q + digits < text.size() && std::isdigit(static_cast<unsigned char>(text[q + digits]))))
        return Status::InvalidArgument(path + ": byte " + std::to_string(at) + ": a matrix's " + key +
                                       " must be a number from 0 to " + std::to_string(max_dim));
    }
  }
  return text;
}

}  // namespace saccade
