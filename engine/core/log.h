// Logging. The engine logs through these functions; spdlog writes to stderr by
// default, and the application can attach further sinks (the GUI's log view,
// a test collector). Sinks may be called from any thread.
#pragma once

#include <memory>
#include <string>

#include <fmt/format.h>

namespace saccade {

enum class LogLevel { kTrace, kDebug, kInfo, kWarn, kError, kOff };

class LogSink {
 public:
  virtual ~LogSink() = default;
  virtual void write(LogLevel level, const std::string& message) = 0;
};

void AddLogSink(std::shared_ptr<LogSink> sink);
void RemoveLogSink(const std::shared_ptr<LogSink>& sink);
void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();
// Turns the default stderr output on or off (sinks keep receiving messages).
void SetStderrLogging(bool on);
// "trace", "debug", "info", "warn", "error", "off"; false if unknown.
bool ParseLogLevel(const std::string& name, LogLevel* level);

void Log(LogLevel level, const std::string& message);

template <class... A>
void LogDebug(fmt::format_string<A...> f, A&&... a) { Log(LogLevel::kDebug, fmt::format(f, std::forward<A>(a)...)); }
template <class... A>
void LogInfo(fmt::format_string<A...> f, A&&... a) { Log(LogLevel::kInfo, fmt::format(f, std::forward<A>(a)...)); }
template <class... A>
void LogWarn(fmt::format_string<A...> f, A&&... a) { Log(LogLevel::kWarn, fmt::format(f, std::forward<A>(a)...)); }
template <class... A>
void LogError(fmt::format_string<A...> f, A&&... a) { Log(LogLevel::kError, fmt::format(f, std::forward<A>(a)...)); }

}  // namespace saccade
