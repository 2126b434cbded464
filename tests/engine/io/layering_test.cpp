// The layers point one way: core below io, io below session. The readers know
// nothing of sessions (opening a session is the session layer's OpenEventInput),
// and the rig type lives in core beside the camera model.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace saccade {
namespace {

namespace fs = std::filesystem;

// Every `#include "engine/<layer>/..."` line of the sources under `dir`.
std::vector<std::string> IncludesOf(const fs::path& dir, const std::string& layer) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".h" && ext != ".cpp") continue;
    std::ifstream in(e.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      if (line.rfind("#include \"engine/" + layer + "/", 0) == 0)
        out.push_back(e.path().filename().string() + ":" + std::to_string(n) + ": " + line);
  }
  return out;
}

TEST(LayeringTest, ReadersAndCoreDoNotReachUp) {
  const char* src = std::getenv("SACCADE_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const fs::path engine = fs::path(src) / "engine";
  for (const auto& up : {"session", "ttc", "detect", "sim", "annot", "motion", "repr", "eval"}) {
    const auto io = IncludesOf(engine / "io", up);
    EXPECT_TRUE(io.empty()) << "engine/io includes engine/" << up << ": " << (io.empty() ? "" : io.front());
  }
  for (const auto& up : {"io", "session", "ttc", "detect", "sim", "annot", "motion", "repr", "eval"}) {
    const auto core = IncludesOf(engine / "core", up);
    EXPECT_TRUE(core.empty()) << "engine/core includes engine/" << up << ": " << (core.empty() ? "" : core.front());
  }
  EXPECT_TRUE(fs::exists(engine / "core" / "rig.h"));
  EXPECT_FALSE(fs::exists(engine / "session" / "rig.h"));
}

}  // namespace
}  // namespace saccade
