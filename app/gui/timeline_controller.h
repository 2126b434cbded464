// TimelineController: the one current time every view shows, the visible range,
// in/out points and play state (speeds from 1/1000x to 10x, loop). Views request
// changes; the controller clamps them and announces the result.
//
// Live mode, for a recording that is still arriving: the range grows
// (extend_to), the playhead stays at the newest data and the visible range
// shows the last history_us of it. Any seek the user makes elsewhere (a click,
// a key, playing) leaves Live mode; back_to_live() returns.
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
  // Live mode (see above). live_available(): the sequence is still arriving.
  bool live() const { return live_; }
  bool live_available() const { return live_available_; }
  void set_live_available(bool on);
  qint64 history_us() const { return history_us_; }
  void set_history_us(qint64 us);
  // The recording now reaches t1_us: the range grows (in / out too, when it
  // reached the old end); in Live mode the playhead and the view follow.
  void extend_to(qint64 t1_us);

 public slots:
  void set_live(bool on);
  void back_to_live() { set_live(true); }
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
  void range_changed(qint64 t0_us, qint64 t1_us);
  void live_changed(bool live);
  void live_available_changed(bool available);

 private:
  TimeRange range_{0, 1};
  TimeRange visible_{0, 1};
  TimeRange in_out_{0, 1};
  qint64 t_us_ = 0;
  double speed_ = 1.0;
  bool loop_ = true;
  bool absolute_ = false;
  bool live_ = false, live_available_ = false;
  qint64 history_us_ = 10'000'000;
  void follow_end();
  double carry_us_ = 0;  // sub-microsecond remainder of slow-motion playback
  QTimer timer_;
  QElapsedTimer clock_;
};

}  // namespace saccade::app
