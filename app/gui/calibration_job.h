// CalibrationJob: the calibration wizard's work on a worker thread. extract()
// opens the blinking-pattern recording and its RGB frames and finds the still
// poses and their corners (calib::ExtractPosePairs), with a thumbnail of each
// camera's view per pose; calibrate() calibrates the rig from the poses the user
// kept and computes what the results page shows (residuals, coverage,
// rectification, transfer and parallax). Progress is posted to the GUI thread.
#pragma once

#include <QImage>
#include <QObject>
#include <QString>
#include <atomic>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "app/gui/gui_handover.h"
#include "calibration/blink.h"
#include "calibration/corner_truth.h"
#include "calibration/diagnostics.h"
#include "calibration/event_rgb.h"
#include "calibration/time_offset.h"
#include "engine/io/open.h"

namespace saccade {
struct Sequence;
}

namespace saccade::app {

struct ExtractRequest {
  std::string events, frames;  // paths of the two recordings; no frames: an event camera alone
  calib::CheckerboardOptions board;
  calib::BlinkOptions blink;
  calib::Detector detector = calib::Detector::kAuto;
  io::OpenOptions open;
  // The simulator's truth (gt/poses.csv, gt/corners.csv), "" without it.
  std::string true_poses, true_corners;
  // The open sequence: its events are used instead of opening `events` again when it is that file.
  std::shared_ptr<Sequence> sequence;
  // The RGB exposure: with it the clocks' offset is measured from the blink (0: not measured).
  int64_t rgb_exposure_us = 0;
};

struct ExtractedPoses {
  std::vector<calib::PosePair> poses;
  // Per pose, each camera's view with its corners drawn (BGR; the RGB frame scaled to at most 480
  // rows).
  std::vector<cv::Mat> event_views, rgb_views;
  cv::Size event_size, rgb_size;
  std::vector<calib::TruePose> truth;  // empty without ground truth
  bool event_only = false;             // no RGB frames were given: an event camera alone
  // The RGB clock's offset measured from the blink, or why it was not.
  std::optional<calib::TimeOffsetEstimate> time_offset;
  std::string time_offset_why;
};

struct CalibrationOutcome {
  calib::EventRgbResult result;
  // An event camera alone (ExtractedPoses::event_only): its calibration; `result` stays empty.
  std::optional<calib::MonoResult> event_only;
  std::string event_corners;  // which corners calibrated it (calib::DescribeCornerFits)
  std::vector<int> pose_indices;  // into ExtractedPoses::poses, per calibrated pair
  std::vector<calib::ViewResiduals> event_residuals, rgb_residuals;  // per pair (by name)
  cv::Mat event_coverage, rgb_coverage;  // corners per cell (calib::CoverageMap)
  double rectified_row_error_px = 0;
  double pattern_depth_m = 0;  // median depth of the board's centre in the event camera
  std::vector<RigidTransform> event_from_board;    // per pair
  std::optional<calib::CornerError> corner_error;  // of the calibrated poses, with ground truth
};

class CalibrationJob : public QObject {
  Q_OBJECT
 public:
  explicit CalibrationJob(QObject* parent = nullptr);
  ~CalibrationJob() override;  // cancels and joins

  void extract(ExtractRequest request);
  // Calibrates with the poses at `indices` of the last extraction.
  void calibrate(std::vector<int> indices, calib::CheckerboardOptions board,
                 calib::MonoOptions options);
  void cancel() { cancel_ = true; }
  bool running() const { return running_; }

  // GUI thread, after extracted() / calibrated() succeeded.
  const ExtractedPoses& poses() const { return *poses_; }
  bool has_poses() const { return poses_ != nullptr; }
  const CalibrationOutcome& outcome() const { return *outcome_; }
  bool has_outcome() const { return outcome_ != nullptr; }

 signals:
  void progress(double fraction, const QString& stage);
  void extracted(bool ok, const QString& message);
  void calibrated(bool ok, const QString& message);

 private:
  // Runs `work` on the worker thread with a way to post to the GUI thread and a
  // throttled, cancellable progress reporter.
  using Post = std::function<void(std::function<void(CalibrationJob*)>)>;
  void start(std::function<void(const Post&, const Progress&)> work);
  void join();
  GuiHandover handover_;  // before the worker: it outlives the join
  std::thread worker_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> running_{false};
  std::shared_ptr<const ExtractedPoses> poses_;
  std::shared_ptr<const CalibrationOutcome> outcome_;
};

// A view with its corners drawn (OpenCV's drawChessboardCorners), BGR, scaled to at most
// max_height rows (0: as it is).
cv::Mat CornersView(const cv::Mat& image, const calib::CornerView& view, cv::Size pattern,
                    int max_height);

}  // namespace saccade::app
