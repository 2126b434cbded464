// ProgressThrottle: lets a worker thread post a progress update to the GUI at
// most every 100 ms (and always the last one). Readers report thousands of times
// per second, and each update repaints a progress bar synchronously: unthrottled,
// they kept the GUI thread from the user's input for hundreds of milliseconds.
// Used from one thread (the job's worker).
#pragma once

#include <chrono>

namespace saccade::app {

class ProgressThrottle {
 public:
  bool due(double fraction) {
    const auto now = std::chrono::steady_clock::now();
    if (fraction < 1.0 && started_ && now - last_ < std::chrono::milliseconds(100)) return false;
    started_ = true;
    last_ = now;
    return true;
  }

 private:
  bool started_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace saccade::app
