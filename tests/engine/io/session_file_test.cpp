#include "engine/session/session_file.h"

#include <gtest/gtest.h>

#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

// Found by fuzz-session: nlohmann-json reports a number too large for any type as
// out_of_range, not as a parse error; it escaped ReadSessionFile.
TEST(SessionFileTest, DamagedJsonIsABadInputError) {
  const std::string dir = test::ScratchDir("");
  test::WriteFile(dir + "/big.saccade", "{\"saccade_session\": 1, \"seed\": 1" + std::string(400, '6') + "}");
  const auto big = ReadSessionFile(dir + "/big.saccade");
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.status().code(), StatusCode::kBadInput);
  EXPECT_NE(big.status().message().find("big.saccade: not valid JSON"), std::string::npos) << big.status().message();

  test::WriteFile(dir + "/cut.saccade", "{\"saccade_session\": 1, \"sources\": {\"events\": ");
  const auto cut = ReadSessionFile(dir + "/cut.saccade");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.status().message().find("cut.saccade: not valid JSON at byte"), std::string::npos) << cut.status().message();

  test::WriteFile(dir + "/types.saccade", "{\"saccade_session\": 1, \"sources\": [1, 2]}");
  const auto types = ReadSessionFile(dir + "/types.saccade");
  ASSERT_FALSE(types.ok());
  EXPECT_EQ(types.status().code(), StatusCode::kBadInput);
}

}  // namespace
}  // namespace saccade
