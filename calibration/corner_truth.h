// Corner error against ground truth: the calibration-rig scenario writes every
// still pose's interval (gt/poses.csv) and the true position of every inner
// corner in each camera (gt/corners.csv). An extracted pose is matched to the
// true pose whose still interval it overlaps most; its corners, in the order
// the detector returned them (either end of the board first), are compared
// with the true ones.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/blink.h"
#include "engine/core/status.h"

namespace saccade::calib {

struct TruePose {
  int64_t t0_us = 0, t1_us = 0;
  std::vector<cv::Point2f> event, rgb;  // the board's row-major corner order
};

// Reads gt/poses.csv and gt/corners.csv; errors name the file and line.
Result<std::vector<TruePose>> ReadCornerTruth(const std::string& poses_csv, const std::string& corners_csv);

struct CornerError {
  double event_rms_px = 0, rgb_rms_px = 0;  // over every matched corner of the camera
  double event_max_px = 0, rgb_max_px = 0;
  size_t event_views = 0, rgb_views = 0;    // views matched to a true pose with every corner
  // Mean detected-minus-true offset per camera (a systematic shift shows here).
  cv::Point2d event_bias_px, rgb_bias_px;
};

CornerError CornerErrors(const std::vector<PosePair>& poses, const std::vector<TruePose>& truth);

}  // namespace saccade::calib
