// CalibrationWizard: Calibrate mode, the event + RGB rig calibration a first-time
// user can follow, one step after the other (the step list on the left, Back and
// Next below):
//   1 Pattern     the blinking checkerboard to record with (PatternWindow)
//   2 Recordings  the events and RGB frames of that recording, the board, the blink period
//   3 Poses       the still poses found, event view and RGB frame side by side
//                 (CornerGallery): include or exclude each, adjust the RGB time offset
//   4 Calibrate   the model and its flags; runs in the background with progress
//   5 Results     figures with uncertainties, per-pose chart, residuals, coverage, 3-D rig
//   6 Verify      events drawn on the RGB frame while scrubbing, transfer and parallax
//   7 Export      the rig as Saccade JSON, OpenCV YAML or a Kalibr camchain; attach to the session
#pragma once

#include <QWidget>
#include <memory>
#include <optional>

#include "app/gui/calibration_job.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QStackedWidget;

namespace saccade::widgets {
class CornerGallery;
class ImageView;
class PatternWindow;
}  // namespace saccade::widgets

namespace saccade::app {

class CalibrationResults;
class CalibrationVerify;

class CalibrationWizard : public QWidget {
  Q_OBJECT
 public:
  enum Step { kPattern, kRecordings, kPoses, kCalibrate, kResults, kVerify, kExport, kStepCount };

  explicit CalibrationWizard(QWidget* parent = nullptr);
  ~CalibrationWizard() override;

  // The open sequence: its recordings and its session's board fill step 2.
  void set_sequence(std::shared_ptr<Sequence> seq);
  void set_time(qint64 t_us);
  // The session's RGB frames offset as the views apply it (for the Verify step).
  void set_frames_offset_us(qint64 us);
  void set_interactive(bool on) { interactive_ = on; }

  void go_to(Step s);
  Step step() const;
  static QString StepName(Step s);

  // The actions of the steps (also what the buttons do).
  widgets::PatternWindow* show_pattern();
  void extract();
  void calibrate();
  void exclude_and_recalibrate(const std::vector<int>& poses);
  Status export_rig(const QString& path);
  // The Export step's note on what the chosen format would change (Kalibr: k3).
  void update_export_note();
  // Names the exported rig (a Saccade JSON copy when exported in another format) in the session.
  void attach_to_session();

  // The form's values.
  Result<calib::CheckerboardOptions> board() const;
  calib::BlinkOptions blink() const;
  calib::MonoOptions mono_options() const;
  // The rig found (with the RGB time offset used), or the one loaded last by
  // load_rig, whichever came later; nullopt before either.
  std::optional<Rig> rig() const { return rig_; }
  // Reads a rig file in any format (MATLAB's stereoParameters JSON too) to verify,
  // export or attach it.
  Status load_rig(const QString& path);

  CalibrationJob* job() const { return job_; }
  widgets::CornerGallery* gallery() const { return gallery_; }
  CalibrationResults* results() const { return results_; }
  CalibrationVerify* verify() const { return verify_; }
  widgets::PatternWindow* pattern_window() const { return pattern_; }
  QString last_message() const { return message_; }
  QString exported_path() const { return exported_; }

 signals:
  void status(const QString& message);
  void busy(bool running);
  // The rig file to name in the session (the caller writes the session and reloads).
  void attach_requested(const QString& rig_path);

 private:
  QWidget* build_pattern_page();
  QWidget* build_recordings_page();
  QWidget* build_poses_page();
  QWidget* build_calibrate_page();
  QWidget* build_export_page();
  void fill_gallery();
  void update_nav();
  void say(const QString& m, bool error = false);
  void on_extracted(bool ok, const QString& m);
  void on_calibrated(bool ok, const QString& m);

  bool interactive_ = true;
  std::shared_ptr<Sequence> seq_;
  CalibrationJob* job_ = nullptr;
  std::optional<Rig> rig_;
  QString message_, exported_;
  QListWidget* steps_ = nullptr;
  QStackedWidget* pages_ = nullptr;
  QPushButton* back_ = nullptr;
  QPushButton* next_ = nullptr;
  QLabel* message_label_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QPushButton* cancel_ = nullptr;
  // 1
  QSpinBox* squares_x_ = nullptr;
  QSpinBox* squares_y_ = nullptr;
  QSpinBox* square_px_ = nullptr;
  QSpinBox* period_ms_ = nullptr;
  QComboBox* monitor_ = nullptr;
  widgets::PatternWindow* pattern_ = nullptr;
  // 2
  QLineEdit* events_path_ = nullptr;
  QLineEdit* frames_path_ = nullptr;
  QSpinBox* inner_cols_ = nullptr;
  QSpinBox* inner_rows_ = nullptr;
  QDoubleSpinBox* square_m_ = nullptr;
  QSpinBox* blink_us_ = nullptr;
  QComboBox* detector_ = nullptr;
  // 3
  QSpinBox* offset_us_ = nullptr;
  QLabel* measured_offset_ = nullptr;
  QPushButton* use_offset_ = nullptr;
  int64_t rgb_exposure_us_ = 0;  // from the session's board (rgb_exposure_us)
  widgets::CornerGallery* gallery_ = nullptr;
  widgets::ImageView* preview_ = nullptr;
  QLabel* poses_summary_ = nullptr;
  // 4
  QComboBox* model_ = nullptr;
  QCheckBox* fix_k3_ = nullptr;
  QCheckBox* fix_aspect_ = nullptr;
  QCheckBox* zero_tangential_ = nullptr;
  QCheckBox* weight_views_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  // 5, 6
  CalibrationResults* results_ = nullptr;
  CalibrationVerify* verify_ = nullptr;
  // 7
  QComboBox* format_ = nullptr;
  QLineEdit* export_path_ = nullptr;
  QPlainTextEdit* export_preview_ = nullptr;
  QLabel* export_note_ = nullptr;  // what the chosen format changes of the rig, before writing
};

}  // namespace saccade::app
