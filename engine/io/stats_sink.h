// The sink every decode goes through first: counts what goes by (events, ON
// events, time range, triggers, IMU), checks coordinates against a declared
// geometry, and forwards to the next sink (the cache, memory, or a writer).
#pragma once

#include <algorithm>
#include <limits>
#include <string>

#include "engine/io/decode_sink.h"
#include "engine/io/recording.h"

namespace saccade::io {

// Counts what goes by, checks coordinates against a declared geometry, forwards.
class StatsSink final : public DecodeSink {
 public:
  StatsSink(DecodeSink* next, int width, int height) : next_(next), width_(width), height_(height) {}

  Status on_events(const Event* e, size_t n) override {
    if (n == 0) return Status::Ok();
    if (count_ == 0) t_first_ = e[0].t_us;
    // One pass without branches for the counts and the largest coordinates; the
    // geometry is checked on those, and only a batch that breaks it is searched.
    uint64_t on = 0;
    int mx = max_x_, my = max_y_;
    for (size_t i = 0; i < n; ++i) {
      on += e[i].polarity > 0;
      mx = std::max<int>(mx, e[i].x);
      my = std::max<int>(my, e[i].y);
    }
    const int w = width_ > 0 ? width_ : std::numeric_limits<int>::max();
    const int h = height_ > 0 ? height_ : std::numeric_limits<int>::max();
    if (mx >= w || my >= h) {
      for (size_t i = 0; i < n; ++i)
        if (e[i].x >= w || e[i].y >= h)
          return Status::BadInput("event " + std::to_string(count_ + i) + " at t=" + std::to_string(e[i].t_us) +
                                  " us: (" + std::to_string(e[i].x) + ", " + std::to_string(e[i].y) +
                                  ") lies outside the declared " + std::to_string(width_) + "x" +
                                  std::to_string(height_) + " sensor (--size overrides the geometry)");
    }
    on_ += on;
    max_x_ = mx;
    max_y_ = my;
    t_last_ = e[n - 1].t_us;
    count_ += n;
    return next_->on_events(e, n);
  }
  Status on_subpixel(const float* xy, size_t n) override { return next_->on_subpixel(xy, n); }
  Status on_triggers(const Trigger* t, size_t n) override {
    Extend(t, n, &triggers_, &tr_first_, &tr_last_);
    return next_->on_triggers(t, n);
  }
  Status on_imu(const ImuSample* s, size_t n) override {
    Extend(s, n, &imu_, &imu_first_, &imu_last_);
    return next_->on_imu(s, n);
  }

  // Completes the reader's header facts with what the data showed.
  Status finish(SourceInfo* info) const {
    info->event_count = count_;
    info->on_events = on_;
    info->t_first_us = count_ ? t_first_ : 0;
    info->t_last_us = count_ ? t_last_ : 0;
    if (info->width <= 0 || info->height <= 0) {
      info->width = count_ ? max_x_ + 1 : 0;
      info->height = count_ ? max_y_ + 1 : 0;
      info->geometry_from_data = true;
      info->warnings.push_back("the file gives no sensor size: using the largest coordinate + 1, " +
                               std::to_string(info->width) + "x" + std::to_string(info->height) +
                               " (--size overrides)");
    }
    info->streams.insert(info->streams.begin(), StreamInfo{"events", "events", count_, info->t_first_us, info->t_last_us});
    if (triggers_) info->streams.push_back(StreamInfo{"triggers", "triggers", triggers_, tr_first_, tr_last_});
    if (imu_) info->streams.push_back(StreamInfo{"imu", "imu", imu_, imu_first_, imu_last_});
    if (info->geometry_from_data && (info->width > kMaxSensorSide || info->height > kMaxSensorSide))
      return Status::BadInput(info->path + ": events reach (" + std::to_string(max_x_) + ", " + std::to_string(max_y_) +
                              "), beyond the largest sensor Saccade takes (" + std::to_string(kMaxSensorSide) + "x" +
                              std::to_string(kMaxSensorSide) + "); wrong columns or a damaged file?");
    return Status::Ok();
  }

 private:
  // Counts a side stream's samples and widens its time range.
  template <class Sample>
  static void Extend(const Sample* s, size_t n, uint64_t* count, int64_t* first, int64_t* last) {
    for (size_t i = 0; i < n; ++i) {
      *first = std::min(*first, s[i].t_us);
      *last = std::max(*last, s[i].t_us);
    }
    *count += n;
  }

  DecodeSink* next_;
  int width_, height_;
  uint64_t count_ = 0, on_ = 0, triggers_ = 0, imu_ = 0;
  int64_t t_first_ = 0, t_last_ = 0;
  int64_t tr_first_ = std::numeric_limits<int64_t>::max(), tr_last_ = std::numeric_limits<int64_t>::min();
  int64_t imu_first_ = std::numeric_limits<int64_t>::max(), imu_last_ = std::numeric_limits<int64_t>::min();
  int max_x_ = 0, max_y_ = 0;
};

}  // namespace saccade::io
