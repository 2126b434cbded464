// CalibrationResults: the wizard's results page. The numbers with their standard
// deviations, MATLAB's per-pose error chart (select bars, exclude them and
// recalibrate; the proposed outliers one click away), the selected pose with its
// residual vectors, each camera's corner coverage as a heat map, and the rig in
// 3-D, camera- or pattern-centric.
#pragma once

#include <QWidget>
#include <set>

#include "app/gui/calibration_job.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class QSpinBox;
class QTabWidget;

namespace saccade::widgets {
class ImageView;
class ReprojectionChart;
class RigView;
}  // namespace saccade::widgets

namespace saccade::app {

class CalibrationResults : public QWidget {
  Q_OBJECT
 public:
  explicit CalibrationResults(QWidget* parent = nullptr);
  // Shows an outcome; `poses` are the extracted poses it was made from.
  void set_outcome(const CalibrationOutcome& outcome, const ExtractedPoses& poses,
                   const calib::CheckerboardOptions& board);
  widgets::ReprojectionChart* chart() const { return chart_; }
  widgets::RigView* rig_view() const { return rig_view_; }
  widgets::ImageView* residual_view() const { return residual_view_; }
  widgets::ImageView* coverage_view() const { return coverage_view_; }
  widgets::ImageView* rectified_view() const { return rectified_view_; }
  QTabWidget* tabs() const { return tabs_; }
  QString summary_text() const;
  // Shows pose i of the chart (its residuals, in the camera chosen).
  void show_pose(int chart_index);
  // The chart's selection, as indices into the extracted poses.
  std::vector<int> selected_poses() const;
  // Selects the proposed outlier pairs in the chart.
  void select_proposed();

  // A coverage map (corners per cell) drawn over the image size, as a heat map with counts.
  static QImage CoverageImage(const cv::Mat& coverage, cv::Size image, const QString& title);

 signals:
  // Exclude these extracted poses and calibrate again.
  void exclude_requested(const std::vector<int>& poses);

 private:
  QLabel* numbers_ = nullptr;
  widgets::ReprojectionChart* chart_ = nullptr;
  QPushButton* exclude_ = nullptr;
  QPushButton* propose_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  widgets::ImageView* residual_view_ = nullptr;
  QComboBox* residual_camera_ = nullptr;
  QSpinBox* magnify_ = nullptr;
  widgets::ImageView* coverage_view_ = nullptr;
  widgets::ImageView* rectified_view_ = nullptr;
  widgets::RigView* rig_view_ = nullptr;
  QCheckBox* pattern_centric_ = nullptr;
  const CalibrationOutcome* outcome_ = nullptr;
  const ExtractedPoses* poses_ = nullptr;
  int shown_ = -1;
  int rectified_pose_ = -1;  // the extracted pose the rectified picture shows
};

}  // namespace saccade::app
