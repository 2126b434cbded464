// Where decoders put what they decode. Decoders call the sink with batches in
// time order; the sink may write a cache file, fill memory, or count.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/core/event.h"
#include "engine/core/event_buffer.h"
#include "engine/core/status.h"
#include "engine/io/recording.h"

namespace saccade::io {

class DecodeSink {
 public:
  virtual ~DecodeSink() = default;
  // Events, time-sorted across calls (decoders guarantee the order). The pointer
  // is valid only during the call.
  virtual Status on_events(const Event* events, size_t n) = 0;
  // Sub-pixel positions for the events of the previous on_events() call (x, y pairs).
  virtual Status on_subpixel(const float* xy, size_t n) {
    (void)xy;
    (void)n;
    return Status::Ok();
  }
  virtual Status on_triggers(const Trigger* t, size_t n) {
    (void)t;
    (void)n;
    return Status::Ok();
  }
  virtual Status on_imu(const ImuSample* s, size_t n) {
    (void)s;
    (void)n;
    return Status::Ok();
  }
};

// What a sink that writes the cut [t0, t1) of a stream does with each batch:
// checks time order (across batches too), then finds the batch's part in the cut.
class TimeCut {
 public:
  TimeCut(int64_t t0_us, int64_t t1_us) : t0_(t0_us), t1_(t1_us) {}
  Status take(const Event* e, size_t n, const Event** begin, const Event** end) {
    const size_t sorted = FirstOutOfOrder(e, n, last_t_);
    if (sorted < n)
      return EventBuffer::OutOfOrder(seen_ + sorted, e[sorted].t_us, sorted > 0 ? e[sorted - 1].t_us : last_t_);
    if (n > 0) last_t_ = e[n - 1].t_us;
    seen_ += n;
    *begin = std::lower_bound(e, e + n, t0_, [](const Event& a, int64_t t) { return a.t_us < t; });
    *end = std::lower_bound(*begin, e + n, t1_, [](const Event& a, int64_t t) { return a.t_us < t; });
    return Status::Ok();
  }
  bool contains(int64_t t_us) const { return t_us >= t0_ && t_us < t1_; }

 private:
  int64_t t0_, t1_;
  int64_t last_t_ = INT64_MIN;
  uint64_t seen_ = 0;
};

// Collects everything in memory (tests, small files, and decoding without a cache).
class MemorySink final : public DecodeSink {
 public:
  Status on_events(const Event* e, size_t n) override { return events.append(e, n); }
  Status on_subpixel(const float* xy, size_t n) override {
    subpixel_xy.insert(subpixel_xy.end(), xy, xy + 2 * n);
    return Status::Ok();
  }
  Status on_triggers(const Trigger* t, size_t n) override {
    triggers.insert(triggers.end(), t, t + n);
    return Status::Ok();
  }
  Status on_imu(const ImuSample* s, size_t n) override {
    imu.insert(imu.end(), s, s + n);
    return Status::Ok();
  }

  EventBuffer events;
  std::vector<Trigger> triggers;
  std::vector<ImuSample> imu;
  std::vector<float> subpixel_xy;
};

// Decoders fill a fixed batch and hand it to the sink when full. Keeps the inner
// loops free of virtual calls.
class EventBatch {
 public:
  static constexpr size_t kCapacity = 1 << 15;
  explicit EventBatch(DecodeSink* sink) : sink_(sink), buf_(kCapacity) {}
  // Where the next flush goes (a batch kept across calls that bring their own sink).
  void set_sink(DecodeSink* sink) { sink_ = sink; }
  Event* data() { return buf_.data(); }
  // Number of free slots at the end.
  size_t room() const { return kCapacity - n_; }
  size_t size() const { return n_; }
  Event* tail() { return buf_.data() + n_; }
  void commit(size_t k) { n_ += k; }
  void push(const Event& e) { buf_[n_++] = e; }
  Status flush() {
    if (n_ == 0) return Status::Ok();
    Status st = sink_->on_events(buf_.data(), n_);
    emitted_ += n_;
    n_ = 0;
    return st;
  }
  uint64_t emitted() const { return emitted_ + n_; }

 private:
  DecodeSink* sink_;
  std::vector<Event> buf_;
  size_t n_ = 0;
  uint64_t emitted_ = 0;
};

}  // namespace saccade::io
