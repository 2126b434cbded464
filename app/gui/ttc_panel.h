// TtcPanel: the time-to-collision pipeline of the Pipelines dock: method, window,
// step and target; "Run over range" (a background job whose estimates appear in
// the TTC and IWE-contrast plots as they are made), "Estimate at playhead"
// (recomputed while scrubbing, throttled, with the IWE before and after warping),
// and a method comparison table exportable as CSV or Markdown.
#pragma once

#include <QElapsedTimer>
#include <QImage>
#include <QWidget>
#include <map>
#include <memory>
#include <optional>

#include "app/gui/sequence_views.h"
#include "engine/session/sequence.h"
#include "engine/ttc/ttc_inputs.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QTableWidget;
class QTimer;

namespace saccade::widgets {
class PlotPanel;
struct TimeSeries;
}

namespace saccade::app {

class TtcJob;

class TtcPanel : public QWidget {
  Q_OBJECT
 public:
  explicit TtcPanel(widgets::PlotPanel* plots, QWidget* parent = nullptr);
  ~TtcPanel() override;

  void set_sequence(std::shared_ptr<Sequence> seq);
  // The playhead moved: re-estimates there (throttled) when "at playhead" is on.
  void set_time(qint64 t_us);
  // Range used by "Run over range" (default: the whole sequence).
  void set_range(qint64 from_us, qint64 to_us);

  // The options of the form, as saccade-cli ttc would take them.
  ttc::TtcRunOptions options() const;
  ttc::TargetChoice target(QString* error = nullptr) const;
  void set_method(ttc::TtcMethod m);
  // The window: this many box events per estimate (the form's "events").
  void set_events_per_estimate(int events);
  void set_at_playhead(bool on);
  bool at_playhead() const;
  // Live mode: the playhead estimate runs continuously on the newest window (a
  // new request waits for the running one rather than queueing), and each
  // estimate is added to the TTC and IWE-contrast plots as "METHOD live".
  void set_live(bool on);
  bool live() const { return live_mode_; }
  // The live series' estimates so far (time, TTC), e.g. for tests.
  const std::vector<qint64>& live_times() const { return live_at_.t; }
  // The RGB frames' current shift onto the event timeline (the views'), for the
  // pipelines that read frames.
  void set_frames_shift_us(qint64 us) { frames_shift_us_ = us; }
  std::optional<qint64> frames_shift_us() const { return frames_shift_us_; }
  // Targets a fixed box (event-camera pixels, x0,y0,x1,y1), e.g. the event view's ROI.
  void set_fixed_box(int x0, int y0, int x1, int y1);
  // The fixed box field's text ("x0,y0,x1,y1") and whether it is the target.
  QString fixed_box() const;
  bool targets_fixed_box() const;

  // Starts the range run of the chosen method, or of every method (comparison).
  void run_range();
  void compare_methods();
  TtcJob* job() const { return job_; }
  QTableWidget* table() const { return table_; }
  // The table as CSV / Markdown (empty before a comparison).
  QString table_csv() const;
  QString table_markdown() const;

 signals:
  void status(const QString& message);
  // The playhead estimate to draw over the views (nullopt: clear).
  void overlay_changed(const std::optional<TtcOverlay>& overlay);
  // A playhead estimate of the window ending at t_us is on screen now.
  void playhead_shown(qint64 t_us);

 private:
  void start(std::vector<ttc::TtcMethod> methods);
  void on_estimate(const QString& method, qint64 t_us, double ttc_s, double contrast, bool valid);
  void on_finished(bool ok, const QString& message);
  void export_table(bool markdown);
  void request_playhead();

  widgets::PlotPanel* plots_;
  std::shared_ptr<Sequence> seq_;
  double ttc_ceiling_ = 10;  // TtcPlotCeiling of the sequence
  std::optional<qint64> frames_shift_us_;
  TtcJob* job_;
  QComboBox* method_;
  QComboBox* window_kind_;
  QDoubleSpinBox* window_value_;
  QDoubleSpinBox* step_ms_;
  QComboBox* target_kind_;
  QLineEdit* fixed_box_;
  QCheckBox* at_playhead_;
  QPushButton* run_;
  QPushButton* compare_;
  QPushButton* cancel_;
  QProgressBar* progress_;
  QLabel* result_;
  QLabel* run_at_time_;  // the range run's estimates at the playhead, with the reason of an invalid one
  void show_run_at_time();
  QLabel* iwe_before_;
  QLabel* iwe_after_;
  QTableWidget* table_;
  QPushButton* export_csv_;
  QPushButton* export_md_;
  QTimer* playhead_timer_;
  qint64 time_us_ = 0, from_us_ = 0, to_us_ = 0;
  bool playhead_pending_ = false;
  // Live series by method: t, TTC (s), IWE contrast.
  struct Live {
    std::vector<qint64> t;
    std::vector<double> ttc, contrast;
  };
  std::map<QString, Live> live_;
  bool live_mode_ = false;
  Live live_at_;  // Live mode's playhead estimates
  QElapsedTimer images_clock_;  // Live mode: when the IWE insets were last made
  QImage last_before_, last_after_;
  void add_live_estimate(qint64 t_us, double ttc_s, double contrast, bool valid);
  void update_live_plots();
  QTimer* live_plot_timer_ = nullptr;
};

}  // namespace saccade::app
