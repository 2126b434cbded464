// Event + RGB rig calibration from a blinking-checkerboard recording: pose pairs
// (blink.h), stereo calibration of the pairs, and the event -> RGB transfer error
// of the pattern corners by three transfers (paper001_transfer.h): the
// plane-induced homography at the pattern's own depth, the infinite homography
// K_rgb R K_ev^-1 (whose error is the parallax a depth-free transfer cannot
// remove), and paper 001's Eqs. 3-6 as the paper states them.
#pragma once

#include <vector>

#include "calibration/blink.h"
#include "calibration/calibrate.h"
#include "calibration/paper001_transfer.h"
#include "engine/core/rig.h"

namespace saccade::calib {

struct EventRgbResult {
  StereoResult stereo;               // first = event camera, second = RGB camera
  std::vector<PosePair> poses;       // every still interval found
  std::vector<std::string> unused;   // pose names without the board in both cameras
  double transfer_error_px = 0;      // plane-induced homography at the pattern's depth, RMS over corners
  double infinite_homography_error_px = 0;
  TransferFigures transfer;          // all three transfers, mean and RMS (paper001_transfer.h)
  // The rig found, with the RGB time offset its poses were paired with.
  Rig rig() const;
};

Result<EventRgbResult> CalibrateEventRgb(std::vector<PosePair> poses, const CheckerboardOptions& board,
                                         const MonoOptions& options = {}, const Progress& progress = Progress());

// Rotation angle (degrees) between two rotations, and the other differences users check.
struct RigDifference {
  double rotation_deg = 0, translation_mm = 0;  // translation difference in mm when the units are metres
  double event_fx_percent = 0, event_fy_percent = 0, rgb_fx_percent = 0, rgb_fy_percent = 0;
  int64_t reference_offset_us = 0;  // the reference rig's rgb_time_offset_us
};
RigDifference CompareRigs(const Rig& estimate, const Rig& reference);

}  // namespace saccade::calib
