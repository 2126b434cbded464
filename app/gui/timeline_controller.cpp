#include "app/gui/timeline_controller.h"

#include <algorithm>
#include <cmath>

namespace saccade::app {

TimelineController::TimelineController(QObject* parent) : QObject(parent) {
  timer_.setInterval(16);  // ~60 fps
  connect(&timer_, &QTimer::timeout, this, [this] {
    const double ms = clock_.restart();
    advance(ms);
  });
}

void TimelineController::set_range(qint64 t0, qint64 t1) {
  set_live(false);
  range_ = TimeRange(t0, std::max(t1, t0 + 1));
  visible_ = range_;
  in_out_ = range_;
  emit visible_changed(visible_.begin_us, visible_.end_us);
  emit in_out_changed(in_out_.begin_us, in_out_.end_us);
  t_us_ = std::clamp<qint64>(t_us_, range_.begin_us, range_.end_us);
  emit time_origin_changed(time_origin());
  emit range_changed(range_.begin_us, range_.end_us);
  emit time_changed(t_us_);
}

void TimelineController::set_live_available(bool on) {
  if (on == live_available_) return;
  live_available_ = on;
  if (!on) set_live(false);
  emit live_available_changed(on);
}

void TimelineController::set_history_us(qint64 us) {
  history_us_ = std::max<qint64>(us, 100'000);
  if (live_) follow_end();
}

void TimelineController::set_live(bool on) {
  on = on && live_available_;
  if (on == live_) {
    if (on) follow_end();
    return;
  }
  live_ = on;
  if (on && playing()) pause();
  emit live_changed(on);
  if (on) follow_end();
}

void TimelineController::extend_to(qint64 t1) {
  if (t1 <= range_.end_us) return;
  const bool out_at_end = in_out_.end_us == range_.end_us;
  range_ = TimeRange(range_.begin_us, t1);
  if (out_at_end) {
    in_out_ = TimeRange(in_out_.begin_us, t1);
    emit in_out_changed(in_out_.begin_us, in_out_.end_us);
  }
  emit range_changed(range_.begin_us, range_.end_us);
  if (live_) follow_end();
}

void TimelineController::follow_end() {
  const qint64 t1 = range_.end_us;
  const qint64 t0 = std::max<qint64>(range_.begin_us, t1 - history_us_);
  if (t0 != visible_.begin_us || t1 != visible_.end_us) {
    visible_ = TimeRange(t0, std::max<qint64>(t1, t0 + 1));
    emit visible_changed(visible_.begin_us, visible_.end_us);
  }
  if (t_us_ != t1) {
    t_us_ = t1;
    emit time_changed(t_us_);
  }
}

void TimelineController::set_absolute_time(bool absolute) {
  if (absolute == absolute_) return;
  absolute_ = absolute;
  emit time_origin_changed(time_origin());
}

void TimelineController::seek(qint64 t) {
  t = std::clamp<qint64>(t, range_.begin_us, range_.end_us);
  if (t == t_us_) return;
  if (live_) set_live(false);  // the user looks elsewhere: Live mode ends
  t_us_ = t;
  // Keep the playhead in view: scroll the visible range when it leaves it.
  if (t < visible_.begin_us || t > visible_.end_us) {
    const qint64 w = visible_.duration_us();
    qint64 b = std::clamp<qint64>(t - w / 2, range_.begin_us, std::max<qint64>(range_.begin_us, range_.end_us - w));
    set_visible(b, b + w);
  }
  emit time_changed(t_us_);
}

void TimelineController::step(qint64 dt) { seek(t_us_ + dt); }

void TimelineController::set_visible(qint64 t0, qint64 t1) {
  if (live_) {  // zooming while live: the history shown is the new width, ending at the newest data
    set_history_us(t1 - t0);
    return;
  }
  const qint64 min_w = 100;  // 0.1 ms: the deepest zoom
  qint64 w = std::clamp<qint64>(t1 - t0, min_w, range_.duration_us());
  t0 = std::clamp<qint64>(t0, range_.begin_us, range_.end_us - w);
  if (t0 == visible_.begin_us && t0 + w == visible_.end_us) return;
  visible_ = TimeRange(t0, t0 + w);
  emit visible_changed(visible_.begin_us, visible_.end_us);
}

void TimelineController::zoom(double factor, qint64 around) {
  const double w = visible_.duration_us() * factor;
  const double left = (around - visible_.begin_us) * factor;
  set_visible(static_cast<qint64>(std::llround(around - left)), static_cast<qint64>(std::llround(around - left + w)));
}

void TimelineController::set_in(qint64 t) {
  in_out_ = TimeRange(std::clamp<qint64>(t, range_.begin_us, in_out_.end_us - 1), in_out_.end_us);
  emit in_out_changed(in_out_.begin_us, in_out_.end_us);
}

void TimelineController::set_out(qint64 t) {
  in_out_ = TimeRange(in_out_.begin_us, std::clamp<qint64>(t, in_out_.begin_us + 1, range_.end_us));
  emit in_out_changed(in_out_.begin_us, in_out_.end_us);
}

void TimelineController::play() {
  if (playing()) return;
  if (live_) set_live(false);
  if (t_us_ >= in_out_.end_us || t_us_ < in_out_.begin_us) seek(in_out_.begin_us);
  clock_.start();
  carry_us_ = 0;
  timer_.start();
  emit play_state_changed(true);
}

void TimelineController::pause() {
  if (!playing()) return;
  timer_.stop();
  emit play_state_changed(false);
}

void TimelineController::toggle_play() { playing() ? pause() : play(); }

void TimelineController::set_speed(double s) { speed_ = std::clamp(s, 0.001, 10.0); }

void TimelineController::advance(double wall_ms) {
  carry_us_ += wall_ms * 1000.0 * speed_;
  const qint64 dt = static_cast<qint64>(std::floor(carry_us_ + 1e-9));  // 1e-9: sums of tenths
  carry_us_ -= dt;
  if (dt == 0) return;
  qint64 t = t_us_ + dt;
  if (t >= in_out_.end_us) {
    if (loop_) {
      t = in_out_.begin_us + (t - in_out_.end_us) % std::max<qint64>(1, in_out_.duration_us());
    } else {
      t = in_out_.end_us;
      pause();
    }
  }
  seek(t);
}

}  // namespace saccade::app
