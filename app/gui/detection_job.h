// DetectionJob: runs the detection pipelines on a worker thread: over a range
// (DBSCAN region proposals of paper 001, or paper 002's obstacle detector and
// its baselines) or once for the window ending at the playhead. Results come
// back to the GUI thread as signals; a new run cancels the one before.
#pragma once

#include <QImage>
#include <QMetaType>
#include <QObject>
#include <QRectF>
#include <QString>
#include <atomic>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
#include <thread>
#include <vector>

#include "app/gui/gui_handover.h"
#include "engine/detect/obstacle.h"
#include "engine/detect/obstacle_sensors.h"
#include "engine/detect/proposals.h"
#include "engine/session/sequence.h"

namespace saccade::app {

enum class DetectionMethod { kDbscan, kMreq, kFast, kFalanga };
const char* DetectionMethodName(DetectionMethod m);  // as saccade-cli detect --method

struct DetectionSettings {
  DetectionMethod method = DetectionMethod::kDbscan;
  detect::ProposalOptions proposals;  // dbscan
  detect::ObstacleParams obstacle;    // mreq, fast, falanga
  // dbscan over a range: a HOG-SVM model (saccade-cli train-detector) that labels
  // the proposals on the RGB frames through the rig (paper 001's EPCNet); "" = none.
  std::string classifier;
  // Frame timestamp + this = event clock; unset: FramesShiftUs of the sequence.
  std::optional<int64_t> frames_shift_us;
};

// A proposal on the RGB frame with the classifier's label.
struct ClassifiedBox {
  QRectF box;  // RGB pixels
  QString label;
  double score = 0;
};

// Per GT class: AP of the classified proposals at each IoU threshold and COCO AP.
struct ClassMetrics {
  QString label;
  std::vector<double> ap_at;
  double coco_ap = 0;
};

// One window's outcome.
struct DetectionWindow {
  qint64 t0_us = 0, t1_us = 0;
  std::vector<QRectF> boxes;  // event-camera pixels
  double ms = 0;              // detection time of the window
  size_t events = 0;
  double chi = std::numeric_limits<double>::quiet_NaN();  // relative contrast, obstacles with GT
  std::vector<ClassifiedBox> rgb = {};  // with a classifier: the proposals on the RGB frame nearest the end
};

// Figures of a range run against the sequence's GT boxes, as rows of a table.
struct DetectionMetric {
  QString name;
  double value = 0;
};

class DetectionJob : public QObject {
  Q_OBJECT
 public:
  explicit DetectionJob(QObject* parent = nullptr);
  ~DetectionJob() override;  // cancels and joins

  void run_range(std::shared_ptr<Sequence> seq, DetectionSettings settings, qint64 from_us, qint64 to_us);
  // The window ending at t_us; ignored while a range runs.
  void run_at(std::shared_ptr<Sequence> seq, DetectionSettings settings, qint64 t_us);
  void cancel();
  bool running() const { return running_; }
  // Windows and metrics of the last range run (GUI thread, after finished()).
  const std::vector<DetectionWindow>& windows() const { return windows_; }
  const std::vector<DetectionMetric>& metrics() const { return metrics_; }
  // With a classifier: per class and IoU threshold (class_thresholds()).
  const std::vector<ClassMetrics>& class_metrics() const { return class_metrics_; }
  static const std::vector<double>& class_thresholds();

 signals:
  void progress(double fraction);
  void finished(bool ok, const QString& message);
  // The playhead window: its boxes, the event image the detector saw (empty
  // for DBSCAN) and a one-line summary.
  void playhead_result(qint64 t_us, const std::vector<QRectF>& boxes, const QImage& image, const QString& summary);

 private:
  void join();
  // The sequence's IMU, odometry and depth, read once per sequence rather than
  // at every playhead detection. Worker thread only: runs never overlap.
  Result<detect::ObstacleSensors*> SensorsFor(const std::shared_ptr<Sequence>& seq);
  std::optional<std::pair<std::weak_ptr<Sequence>, std::unique_ptr<detect::ObstacleSensors>>> sensors_;
  GuiHandover handover_;  // before the worker: it outlives the join
  std::thread worker_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> running_{false};
  std::vector<DetectionWindow> windows_;
  std::vector<DetectionMetric> metrics_;
  std::vector<ClassMetrics> class_metrics_;
};

}  // namespace saccade::app

Q_DECLARE_METATYPE(std::vector<QRectF>)
