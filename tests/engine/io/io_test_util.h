// Shared helpers of the I/O tests.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "engine/io/open.h"

namespace saccade::test {

// Opens without the cache (or with it, into `cache_dir`), failing the test on error.
inline std::unique_ptr<io::Recording> OpenOrDie(const std::string& path, io::ReadOptions read = {},
                                                const std::string& cache_dir = "") {
  io::OpenOptions o;
  o.read = read;
  o.use_cache = !cache_dir.empty();
  o.cache_dir = cache_dir;
  auto r = io::OpenRecording(path, o);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  if (!r.ok()) return nullptr;
  return std::move(r).value();
}

inline Status OpenError(const std::string& path, io::ReadOptions read = {}) {
  io::OpenOptions o;
  o.read = read;
  o.use_cache = false;
  auto r = io::OpenRecording(path, o);
  // A scan (`info --no-cache`) checks what opening checks, and says it the same way.
  auto scan = io::ScanRecording(path, read);
  EXPECT_EQ(scan.ok(), r.ok()) << (scan.ok() ? r.status().ToString() : scan.status().ToString());
  if (!scan.ok() && !r.ok()) {
    EXPECT_EQ(scan.status().ToString(), r.status().ToString());
  }
  return r.ok() ? Status::Ok() : r.status();
}

inline std::vector<Event> ToVector(const EventSpan& s) { return std::vector<Event>(s.begin(), s.end()); }

}  // namespace saccade::test
