// LiveController: a recording that is still arriving (a file another program is
// writing, a network stream) shown as it grows. It runs the engine's LiveSource,
// announces the Sequence once the first events are in, and then on every frame
// extends the timeline (whose Live mode keeps the playhead at the newest data),
// the timeline's overview and the event-rate plot, marks the gaps of a dropped
// stream, passes the source's messages on, and records the stream to a file
// when asked. It also measures, per arriving piece, the time from arrival to
// the event view's next paint and to the next TTC estimate on screen.
#pragma once

#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QTimer>
#include <deque>
#include <memory>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/read_options.h"
#include "engine/live/live_source.h"
#include "widgets/plot_panel.h"

namespace saccade {
struct Sequence;
}
namespace saccade::widgets {
class TimelineWidget;
}

namespace saccade::app {

class TimelineController;

class LiveController : public QObject {
  Q_OBJECT
 public:
  LiveController(TimelineController* timeline, widgets::TimelineWidget* overview, widgets::PlotPanel* plots,
                 QObject* parent = nullptr);
  ~LiveController() override;

  // Follows `input`: a file (that may still be growing) or tcp://HOST:PORT.
  // sequence_ready comes once its first events are decoded.
  Status start(const QString& input, const live::LiveOptions& options);
  // Stops reading (writing a recording that is on). The sequence stays.
  void stop();
  bool active() const { return source_ != nullptr; }
  QString input() const { return input_; }
  const live::LiveSource* source() const { return source_.get(); }
  const std::shared_ptr<Sequence>& sequence() const { return seq_; }

  // Records what arrives from now on (with `from_start`: everything received)
  // to `path` (.csv, .h5, .raw), written when recording stops, the stream
  // ends, or the source stops.
  Status start_recording(const QString& path, bool from_start = false);
  Result<uint64_t> stop_recording();
  bool recording() const { return !record_path_.isEmpty(); }

  // One line for the status bar: "LIVE  2.1 M ev/s", "stalled", "finished", ...
  QString state_text() const { return state_text_; }

  // Latency, per decoded piece (ms): arrival to the event view's paint, and to
  // the first TTC estimate on screen whose window reaches it.
  struct Latency {
    std::vector<double> drawn_ms, ttc_ms;
  };
  const Latency& latency() const { return latency_; }
  void clear_latency() { latency_ = Latency(); }
  // The event view painted / a TTC estimate of the window ending at t_us is shown.
  void note_painted();
  void note_ttc_shown(qint64 t_us);

  // How often the source is looked at (ms); 16 by default (once per 60 Hz frame).
  void set_interval_ms(int ms) { timer_.setInterval(ms); }

 signals:
  void sequence_ready(std::shared_ptr<Sequence> seq);
  // Nothing came: the file could not be read, or the stream sent no events.
  void failed(const QString& message);
  void message(const QString& text, bool error);
  void state_changed(const QString& text);
  // New events were taken in (the timeline has been extended).
  void grew();
  // The source ended (a file stopped growing, a stream closed), or failed.
  void ended(const QString& why);

 private:
  void tick();
  void update_rate_plot();
  void write_recording();

  TimelineController* timeline_;
  widgets::TimelineWidget* overview_;
  widgets::PlotPanel* plots_;
  QTimer timer_;
  QString input_;
  std::unique_ptr<live::LiveSource> source_;
  std::shared_ptr<Sequence> seq_;
  uint64_t count_ = 0;
  live::LiveState state_ = live::LiveState::kWaiting;
  QString state_text_;
  size_t gaps_shown_ = 0;
  QElapsedTimer since_overview_, since_rate_, since_rate_sample_;
  uint64_t rate_count_ = 0;
  double rate_ev_s_ = 0;
  widgets::TimeSeries rate_;
  uint64_t rate_next_bin_ = 0;
  QString record_path_;
  uint64_t record_from_ = 0;
  // Arrivals not yet drawn / not yet covered by a TTC estimate: (event count after the piece, arrival ns).
  std::deque<std::pair<uint64_t, int64_t>> to_draw_, to_estimate_;
  uint64_t drawn_count_ = 0;  // events the next paint shows
  Latency latency_;
};

}  // namespace saccade::app
