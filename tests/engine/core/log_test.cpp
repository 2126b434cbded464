#include "engine/core/log.h"

#include <gtest/gtest.h>

#include <mutex>
#include <vector>

namespace saccade {
namespace {

class Collect : public LogSink {
 public:
  void write(LogLevel level, const std::string& message) override {
    std::lock_guard<std::mutex> lock(m);
    lines.emplace_back(level, message);
  }
  std::mutex m;
  std::vector<std::pair<LogLevel, std::string>> lines;
};

TEST(LogTest, SinksReceiveMessagesAtOrAboveTheLevel) {
  auto sink = std::make_shared<Collect>();
  AddLogSink(sink);
  SetStderrLogging(false);
  const LogLevel old = GetLogLevel();
  SetLogLevel(LogLevel::kInfo);
  LogDebug("hidden {}", 1);
  LogInfo("decoded {} events from {}", 42, "a.raw");
  LogWarn("geometry missing");
  SetLogLevel(old);
  RemoveLogSink(sink);
  LogError("not collected");
  SetStderrLogging(true);
  ASSERT_EQ(sink->lines.size(), 2u);
  EXPECT_EQ(sink->lines[0].first, LogLevel::kInfo);
  EXPECT_EQ(sink->lines[0].second, "decoded 42 events from a.raw");
  EXPECT_EQ(sink->lines[1].first, LogLevel::kWarn);
}

TEST(LogTest, ParsesLevelNames) {
  LogLevel l;
  EXPECT_TRUE(ParseLogLevel("debug", &l));
  EXPECT_EQ(l, LogLevel::kDebug);
  EXPECT_FALSE(ParseLogLevel("loud", &l));
}

}  // namespace
}  // namespace saccade
