// DetectionPanel: the detection pipelines of the Pipelines dock: method (paper
// 001's DBSCAN region proposals, paper 002's MREQ obstacle detector and its
// FAST / Falanga baselines) and their main options; "Run over range" (a
// background job whose detections are then drawn at every playhead time, with
// plots of detections, time and relative contrast per window and a metrics
// table against the ground truth), and "Detect at playhead" (recomputed while
// scrubbing, throttled, with the event image the detector saw).
#pragma once

#include <QImage>
#include <QWidget>
#include <memory>
#include <optional>

#include "app/gui/detection_job.h"
#include "app/gui/sequence_views.h"
#include "engine/session/sequence.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTableWidget;
class QTimer;

namespace saccade::widgets {
class PlotPanel;
}

namespace saccade::app {

class DetectionPanel : public QWidget {
  Q_OBJECT
 public:
  explicit DetectionPanel(widgets::PlotPanel* plots, QWidget* parent = nullptr);
  ~DetectionPanel() override;

  void set_sequence(std::shared_ptr<Sequence> seq);
  void set_time(qint64 t_us);
  // Live mode: "Detect at playhead" follows the newest window continuously.
  void set_live(bool on);
  void set_range(qint64 from_us, qint64 to_us);

  DetectionSettings settings() const;
  void set_method(DetectionMethod m);
  void set_at_playhead(bool on);
  // The RGB frames' current shift onto the event timeline (the views'), for the
  // pipelines that read frames.
  void set_frames_shift_us(qint64 us) { frames_shift_us_ = us; }
  void run_range();
  DetectionJob* job() const { return job_; }
  QTableWidget* table() const { return table_; }
  QTableWidget* class_table() const { return class_table_; }
  void set_classifier(const QString& model_path);

 signals:
  void status(const QString& message);
  void overlay_changed(const std::optional<DetectionOverlay>& overlay);

 private:
  void on_finished(bool ok, const QString& message);
  void request_playhead();
  // The range results' detections of the window holding t, as the overlay.
  void show_range_result(qint64 t_us);

  widgets::PlotPanel* plots_;
  std::shared_ptr<Sequence> seq_;
  std::optional<qint64> frames_shift_us_;
  DetectionJob* job_;
  QComboBox* method_;
  QDoubleSpinBox* window_ms_;
  QDoubleSpinBox* eps_;
  QSpinBox* min_pts_;
  QSpinBox* split_gap_;
  QLineEdit* classifier_;
  QSpinBox* queue_k_;
  QDoubleSpinBox* n_;
  QPushButton* run_;
  QPushButton* cancel_;
  QProgressBar* progress_;
  QCheckBox* at_playhead_;
  QLabel* result_;
  QLabel* image_;
  QTableWidget* table_;
  QTableWidget* class_table_;
  QTimer* playhead_timer_;
  bool playhead_pending_ = false, playhead_busy_ = false;
  bool live_mode_ = false;
  DetectionMethod range_method_ = DetectionMethod::kDbscan;  // of the results shown
  qint64 time_us_ = 0, from_us_ = 0, to_us_ = 0;
};

}  // namespace saccade::app
