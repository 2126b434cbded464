// Progress and cancellation for long jobs. A job calls report(); the callback
// returns false to ask the job to stop, and the job then returns
// Status::Cancelled() at its next safe point. The CLI passes a callback that
// prints; the GUI's JobRunner passes one that forwards to the GUI thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <functional>
#include <memory>
#include <string>

namespace saccade {

// fraction in [0, 1]; stage names what is being done ("decoding", "writing cache").
using ProgressFn = std::function<bool(double fraction, const std::string& stage)>;

class Progress {
 public:
  Progress() = default;  // reports nowhere, never cancels
  explicit Progress(ProgressFn fn) : state_(std::make_shared<State>()) { state_->fn = std::move(fn); }

  // Reports the fraction of this (sub-)range done. Returns false once cancelled.
  // Calls the callback only when the value moved by at least 1/1000 or the stage changed.
  bool report(double fraction, const std::string& stage = std::string()) const {
    if (!state_) return true;
    if (state_->cancelled.load(std::memory_order_relaxed)) return false;
    const double f = begin_ + (end_ - begin_) * std::clamp(fraction, 0.0, 1.0);
    if (state_->fn && (f - state_->last >= 1e-3 || f >= 1.0 || stage != state_->stage || state_->last < 0)) {
      state_->last = f;
      state_->stage = stage;
      if (!state_->fn(f, stage)) state_->cancelled.store(true, std::memory_order_relaxed);
    }
    return !state_->cancelled.load(std::memory_order_relaxed);
  }

  // True once the callback asked to stop (or cancel() was called).
  bool cancelled() const { return state_ && state_->cancelled.load(std::memory_order_relaxed); }
  void cancel() const {
    if (state_) state_->cancelled.store(true, std::memory_order_relaxed);
  }

  // A reporter for the part [a, b] of this one's range (for jobs in stages).
  Progress sub(double a, double b) const {
    Progress p = *this;
    p.begin_ = begin_ + (end_ - begin_) * a;
    p.end_ = begin_ + (end_ - begin_) * b;
    return p;
  }

 private:
  struct State {
    ProgressFn fn;
    std::atomic<bool> cancelled{false};
    double last = -1.0;
    std::string stage;
  };
  std::shared_ptr<State> state_;
  double begin_ = 0.0;
  double end_ = 1.0;
};

}  // namespace saccade
