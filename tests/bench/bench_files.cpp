#include "tests/bench/bench_files.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"

namespace saccade::bench {

namespace fs = std::filesystem;

const std::string& TempDir() {
  static const std::string d = [] {
    const fs::path p = fs::temp_directory_path() / ("saccade-bench-" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p.string();
  }();
  return d;
}

const std::string& BigRaw() {
  static const std::string path = [] {
    const std::string p = TempDir() + "/big.raw";
    test::WriteFile(p, test::RawFile({"evt 2.0", "format EVT2;height=720;width=1280"}, {}));
    FILE* f = std::fopen(p.c_str(), "ab");
    const size_t piece = 10'000'000;
    for (size_t k = 0; k < kBigEvents / piece; ++k) {
      const int64_t t0 = static_cast<int64_t>(k * piece * kBigSpanUs / kBigEvents);
      const auto ev = test::RandomEvents(piece, 1280, 720, t0, t0 + static_cast<int64_t>(piece * kBigSpanUs / kBigEvents),
                                         static_cast<unsigned>(k));
      const auto words = test::EncodeEvt2(ev);
      std::fwrite(words.data(), 1, words.size(), f);
    }
    std::fclose(f);
    return p;
  }();
  return path;
}

namespace {

struct Cleanup {
  ~Cleanup() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("saccade-bench-" + std::to_string(::getpid())), ec);
  }
} cleanup;

}  // namespace

}  // namespace saccade::bench
