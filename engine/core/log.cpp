#include "engine/core/log.h"

#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <mutex>
#include <vector>

namespace saccade {

namespace {

spdlog::level::level_enum ToSpd(LogLevel l) {
  switch (l) {
    case LogLevel::kTrace: return spdlog::level::trace;
    case LogLevel::kDebug: return spdlog::level::debug;
    case LogLevel::kInfo: return spdlog::level::info;
    case LogLevel::kWarn: return spdlog::level::warn;
    case LogLevel::kError: return spdlog::level::err;
    case LogLevel::kOff: return spdlog::level::off;
  }
  return spdlog::level::info;
}

LogLevel FromSpd(spdlog::level::level_enum l) {
  switch (l) {
    case spdlog::level::trace: return LogLevel::kTrace;
    case spdlog::level::debug: return LogLevel::kDebug;
    case spdlog::level::info: return LogLevel::kInfo;
    case spdlog::level::warn: return LogLevel::kWarn;
    case spdlog::level::err:
    case spdlog::level::critical: return LogLevel::kError;
    default: return LogLevel::kOff;
  }
}

// Forwards spdlog records to the registered saccade sinks.
class DispatchSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  void add(std::shared_ptr<LogSink> s) {
    std::lock_guard<std::mutex> lock(sinks_mutex_);
    sinks_.push_back(std::move(s));
  }
  void remove(const std::shared_ptr<LogSink>& s) {
    std::lock_guard<std::mutex> lock(sinks_mutex_);
    sinks_.erase(std::remove(sinks_.begin(), sinks_.end(), s), sinks_.end());
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    std::vector<std::shared_ptr<LogSink>> copy;
    {
      std::lock_guard<std::mutex> lock(sinks_mutex_);
      copy = sinks_;
    }
    const std::string text(msg.payload.data(), msg.payload.size());
    for (auto& s : copy) s->write(FromSpd(msg.level), text);
  }
  void flush_() override {}

 private:
  std::mutex sinks_mutex_;
  std::vector<std::shared_ptr<LogSink>> sinks_;
};

struct Logging {
  std::shared_ptr<spdlog::sinks::stderr_color_sink_mt> stderr_sink =
      std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  std::shared_ptr<DispatchSink> dispatch = std::make_shared<DispatchSink>();
  std::shared_ptr<spdlog::logger> logger;

  Logging() {
    stderr_sink->set_pattern("saccade: %^%l%$: %v");
    logger = std::make_shared<spdlog::logger>("saccade", spdlog::sinks_init_list{stderr_sink, dispatch});
    logger->set_level(spdlog::level::info);
  }
};

Logging& State() {
  static Logging state;
  return state;
}

}  // namespace

void AddLogSink(std::shared_ptr<LogSink> sink) { State().dispatch->add(std::move(sink)); }
void RemoveLogSink(const std::shared_ptr<LogSink>& sink) { State().dispatch->remove(sink); }
void SetLogLevel(LogLevel level) { State().logger->set_level(ToSpd(level)); }
LogLevel GetLogLevel() { return FromSpd(State().logger->level()); }
void SetStderrLogging(bool on) { State().stderr_sink->set_level(on ? spdlog::level::trace : spdlog::level::off); }

bool ParseLogLevel(const std::string& name, LogLevel* level) {
  static const std::pair<const char*, LogLevel> kNames[] = {
      {"trace", LogLevel::kTrace}, {"debug", LogLevel::kDebug}, {"info", LogLevel::kInfo},
      {"warn", LogLevel::kWarn},   {"error", LogLevel::kError}, {"off", LogLevel::kOff}};
  for (const auto& [n, l] : kNames) {
    if (name == n) {
      *level = l;
      return true;
    }
  }
  return false;
}

void Log(LogLevel level, const std::string& message) { State().logger->log(ToSpd(level), message); }

}  // namespace saccade
