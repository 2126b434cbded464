// TimelineController: the one current time every view shows, the visible range,
// in/out points and play state (speeds from 1/1000x to 10x, loop). Views request
// changes; the controller clamps them and announces the result.
#pragma once

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

#include "engine/core/time_range.h"

namespace saccade::app {

class TimelineController : public QObject {
  Q_OBJECT
 public:
  explicit TimelineController(QObject* parent = nullptr);

  // The sequence's extent [t0, t1]; resets visible range and in/out to it.
  void set_range(qint64 t0_us, qint64 t1_us);
  qint64 time() const { return t_us_; }
  TimeRange range() const { return range_; }
  TimeRange visible() const { return visible_; }
  TimeRange in_out() const { return in_out_; }
  bool playing() const { return timer_.isActive(); }
  double speed() const { return speed_; }
  bool loop() const { return loop_; }
  // The one time base every read-out uses: times are shown as seconds since this
  // origin, the recording's first event by default, or the sensor's own zero with
  // absolute_time (View > Sensor's absolute clock).
  qint64 time_origin() const { return absolute_ ? 0 : range_.begin_us; }
  bool absolute_time() const { return absolute_; }

 public slots:
  void seek(qint64 t_us);
  void step(qint64 dt_us);
  void set_visible(qint64 t0_us, qint64 t1_us);
  void zoom(double factor, qint64 around_us);  // factor < 1 zooms in
  void set_in(qint64 t_us);
  void set_out(qint64 t_us);
  void play();
  void pause();
  void toggle_play();
  void set_speed(double speed);  // clamped to [0.001, 10]
  void set_loop(bool loop) { loop_ = loop; }
  void set_absolute_time(bool absolute);
  // Advances playback by `wall_ms` of wall time (the timer calls it; tests too).
  void advance(double wall_ms);

 signals:
  void time_changed(qint64 t_us);
  void visible_changed(qint64 t0_us, qint64 t1_us);
  void in_out_changed(qint64 t0_us, qint64 t1_us);
  void play_state_changed(bool playing);
  void time_origin_changed(qint64 origin_us);

 private:
  TimeRange range_{0, 1};
  TimeRange visible_{0, 1};
  TimeRange in_out_{0, 1};
  qint64 t_us_ = 0;
  double speed_ = 1.0;
  bool loop_ = true;
  bool absolute_ = false;
  double carry_us_ = 0;  // sub-microsecond remainder of slow-motion playback
  QTimer timer_;
  QElapsedTimer clock_;
};

}  // namespace saccade::app
