// Where tests find shared data and where they may write.
#pragma once

#include <string>

namespace saccade::test {

// ../shared/data/real relative to the checkout (SACCADE_SHARED_DIR overrides).
std::string RealDataDir();
// Path of one file under RealDataDir().
std::string RealData(const std::string& name);
// A folder under the build tree for this test's outputs: empty at the test's first
// call, the same folder on later calls with the same name.
std::string ScratchDir(const std::string& name);
// The seed every test RNG starts from (printed by the test main).
unsigned TestSeed();

}  // namespace saccade::test
