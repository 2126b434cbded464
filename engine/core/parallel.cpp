#include "engine/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace saccade {

namespace {

class Pool {
 public:
  Pool() {
    const size_t n = std::max<size_t>(1, std::thread::hardware_concurrency());
    for (size_t i = 1; i < n; ++i) workers_.emplace_back([this] { loop(); });
    threads_ = n;
  }
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    for (auto& w : workers_) w.join();
  }

  size_t threads() const { return threads_; }

  // chunk == 0: the range in as many contiguous blocks as there are threads;
  // otherwise chunks of `chunk` items (for work of uneven cost). Either way the
  // threads take them in turn until none is left.
  void run(size_t n, size_t chunk, const std::function<void(size_t, size_t)>& fn) {
    if (n == 0) return;
    if (threads_ == 1 || n < 2 || (chunk > 0 && n <= chunk)) {  // one block or one chunk: no hand-off
      fn(0, n);
      return;
    }
    std::unique_lock<std::mutex> call(call_m_, std::defer_lock);  // the pool serves one call at a time
    if (chunk > 0 && !call.try_lock()) {
      // Chunks go to whichever thread is free, so a second caller works through
      // its own on its thread rather than wait for the pool.
      for (size_t b = 0; b < n; b += chunk) fn(b, std::min(n, b + chunk));
      return;
    }
    if (!call.owns_lock()) call.lock();
    {
      std::lock_guard<std::mutex> lock(m_);
      fn_ = &fn;
      n_ = n;
      chunk_ = chunk;
      next_.store(0, std::memory_order_relaxed);
      open_ = true;
      ++generation_;
    }
    cv_.notify_all();
    take(fn);
    // Every item has been taken: the call waits only for the workers still on one,
    // not for those not yet woken (on a busy core that could be a whole time slice),
    // which find the call closed and sleep on.
    std::unique_lock<std::mutex> lock(m_);
    open_ = false;
    done_cv_.wait(lock, [this] { return active_ == 0; });
    fn_ = nullptr;
  }

 private:
  // Takes blocks or chunks until none is left. Without a chunk size the blocks are
  // the threads' shares n * b / threads, taken as chunks are: which thread runs a
  // block does not change where it begins and ends.
  void take(const std::function<void(size_t, size_t)>& fn) {
    if (chunk_ == 0) {
      for (size_t b = next_.fetch_add(1); b < threads_; b = next_.fetch_add(1)) {
        const size_t begin = n_ * b / threads_, end = n_ * (b + 1) / threads_;
        if (begin < end) fn(begin, end);
      }
      return;
    }
    for (size_t b = next_.fetch_add(chunk_); b < n_; b = next_.fetch_add(chunk_)) fn(b, std::min(n_, b + chunk_));
  }

  void loop() {
    size_t seen = 0;
    while (true) {
      const std::function<void(size_t, size_t)>* fn;
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [&] { return stop_ || (open_ && generation_ != seen); });
        if (stop_) return;
        seen = generation_;
        fn = fn_;
        ++active_;
      }
      take(*fn);
      {
        std::lock_guard<std::mutex> lock(m_);
        if (--active_ == 0) done_cv_.notify_one();
      }
    }
  }

  std::vector<std::thread> workers_;
  size_t threads_ = 1;
  std::mutex m_, call_m_;
  std::condition_variable cv_, done_cv_;
  const std::function<void(size_t, size_t)>* fn_ = nullptr;
  size_t n_ = 0, chunk_ = 0, active_ = 0, generation_ = 0;
  std::atomic<size_t> next_{0};
  bool open_ = false;  // a call's items may still be taken
  bool stop_ = false;
};

Pool& GetPool() {
  static Pool pool;
  return pool;
}

}  // namespace

void ParallelFor(size_t n, const std::function<void(size_t, size_t)>& fn) { GetPool().run(n, 0, fn); }

void ParallelForChunks(size_t n, size_t chunk, const std::function<void(size_t begin, size_t end)>& fn) {
  GetPool().run(n, std::max<size_t>(1, chunk), fn);
}

size_t ParallelThreads() { return GetPool().threads(); }

}  // namespace saccade
