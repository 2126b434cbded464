// The readers take paths (they map or stream files), so each fuzz input is
// written to a file of its own in a per-process folder under the temp directory.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace saccade::fuzz {

// This process's folder for fuzz inputs (created on first use).
inline const std::filesystem::path& InputDir() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("saccade-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string WriteInput(const uint8_t* data, size_t size, const std::string& name) {
  const std::string path = (InputDir() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();  // the fuzzer's own folder must be writable
  if (size && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  return path;
}

}  // namespace saccade::fuzz
