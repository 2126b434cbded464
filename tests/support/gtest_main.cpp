// The gtest main of every non-GUI test: seeds the C RNG and reports the seed, so
// every run is deterministic.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "engine/core/log.h"
#include "tests/support/test_data.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  std::srand(saccade::test::TestSeed());
  saccade::SetLogLevel(saccade::LogLevel::kWarn);
  std::printf("test seed: %u\n", saccade::test::TestSeed());
  return RUN_ALL_TESTS();
}
