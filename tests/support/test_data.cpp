#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>

namespace saccade::test {

namespace fs = std::filesystem;

std::string RealDataDir() {
  if (const char* s = std::getenv("SACCADE_SHARED_DIR")) return (fs::path(s) / "data" / "real").string();
  if (const char* src = std::getenv("SACCADE_SOURCE_DIR"))
    return (fs::path(src) / ".." / "shared" / "data" / "real").lexically_normal().string();
  return "../shared/data/real";
}

std::string RealData(const std::string& name) { return (fs::path(RealDataDir()) / name).string(); }

std::string ScratchDir(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string leaf = name;
  if (info) leaf = std::string(info->test_suite_name()) + "." + info->name() + (name.empty() ? "" : "." + name);
  const fs::path p = fs::current_path() / "scratch" / leaf;
  // Emptied the first time a test asks for it, kept for its later calls.
  static std::set<std::string> prepared;
  if (prepared.insert(p.string()).second) {
    std::error_code ec;
    fs::remove_all(p, ec);
  }
  fs::create_directories(p);
  return p.string();
}

unsigned TestSeed() { return 20261213u; }

}  // namespace saccade::test
