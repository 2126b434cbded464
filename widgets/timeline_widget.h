// TimelineWidget: the strip under the views. Draws the event rate over the
// visible range (one count per pixel column, from the recording's per-ms
// index: O(1) per column), the time axis, the in/out range, markers and the
// playhead. Click or drag seeks, the wheel zooms around the cursor, a
// right-button drag pans. It only requests changes; the owner decides.
#pragma once

#include <QWidget>
#include <vector>

#include "engine/core/event_buffer.h"

namespace saccade::widgets {

class TimelineWidget : public QWidget {
  Q_OBJECT
 public:
  explicit TimelineWidget(QWidget* parent = nullptr);

  // Events whose rate is drawn; not owned, must outlive the widget's use (null clears).
  void set_events(const EventBuffer* events);
  void set_time(qint64 t_us);
  // The ticks are labelled in seconds since this time (the application's time base).
  void set_time_origin(qint64 origin_us);
  qint64 time_origin() const { return origin_; }
  void set_visible(qint64 t0_us, qint64 t1_us);
  void set_in_out(qint64 t0_us, qint64 t1_us);
  // Times to mark under the strip (RGB frames, ground truth, estimates).
  void set_markers(std::vector<qint64> t_us);
  const std::vector<qint64>& markers() const { return markers_; }
  // Keyframes of the selected annotation track, drawn as diamonds on the strip.
  void set_keyframes(std::vector<qint64> t_us);
  const std::vector<qint64>& keyframes() const { return keyframes_; }
  // Intervals covered by annotations, drawn as a bar along the top of the strip
  // with its label (jAER's progress bar: "annotated 40 %").
  void set_coverage(std::vector<std::pair<qint64, qint64>> intervals, const QString& label);

  // Stretches where a live stream had dropped (events are missing), drawn as
  // red bands with "gap" across the strip.
  void set_gaps(std::vector<std::pair<qint64, qint64>> gaps);
  const std::vector<std::pair<qint64, qint64>>& gaps() const { return gaps_; }
  // The events grew (a live recording): the overview is counted again.
  void events_grew() { recount(); update(); }

  qint64 time_at(int x) const;  // widget x -> time
  int x_of(qint64 t_us) const;  // time -> widget x
  // Events per pixel column of the current visible range (what the overview draws).
  const std::vector<uint64_t>& column_counts() const { return counts_; }

 signals:
  void seek_requested(qint64 t_us);
  void visible_requested(qint64 t0_us, qint64 t1_us);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void wheelEvent(QWheelEvent*) override;
  void resizeEvent(QResizeEvent*) override;

 private:
  void recount();
  QRect strip() const;

  const EventBuffer* events_ = nullptr;
  qint64 t_ = 0, v0_ = 0, v1_ = 1, in_ = 0, out_ = 1;
  qint64 origin_ = 0;  // tick labels: seconds since this
  std::vector<qint64> markers_, keyframes_;
  std::vector<std::pair<qint64, qint64>> coverage_, gaps_;
  QString coverage_label_;
  std::vector<uint64_t> counts_;
  int drag_x_ = -1;
  qint64 drag_v0_ = 0;
};

}  // namespace saccade::widgets
