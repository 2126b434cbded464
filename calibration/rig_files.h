// Rig files in the formats calibration users move between: Saccade's rig JSON,
// OpenCV's stereo YAML (M1 D1 M2 D2 R T E F, as stereo_calib writes), and Kalibr's
// camchain YAML (cam0 / cam1 with T_cn_cnm1). The first camera of a pair is
// Saccade's event camera, the second its RGB camera, and every format's transform
// is the same one: x_second = R x_first + T (OpenCV's R, T; Kalibr's T_cn_cnm1;
// Saccade's rgb_from_event).
#pragma once

#include <string>
#include <vector>

#include "engine/core/status.h"
#include "engine/core/rig.h"

namespace saccade::calib {

enum class RigFormat { kSaccadeJson, kOpenCvYaml, kKalibrCamchain };

// By name: *.json -> Saccade; *camchain*.yaml / *.yml -> Kalibr; other *.yaml / *.yml -> OpenCV.
Result<RigFormat> RigFormatOf(const std::string& path);

// A camera as a file format can hold it: Kalibr's radtan has k1 k2 p1 p2 and no
// k3, so a camera with k3 is refitted to four coefficients over its sensor (a
// linear least-squares fit on a 16 px grid of its pixels' rays), with how far the
// fitted model's pixels are from the calibrated one's.
struct FormatFit {
  int index = 0;          // 0: the first camera (event or left), 1: the second (RGB or right)
  std::string camera;     // "cam0 (event or left)" or "cam1 (RGB or right)"
  CameraModel fitted;
  double rms_px = 0, max_px = 0;  // over the grid
  bool refitted = false;          // false: the format holds the camera as it is
};
std::vector<FormatFit> FitRigToFormat(const Rig& rig, RigFormat format);
// A refit that moves a pixel further than this is refused: the file would hold
// another camera than the one calibrated.
inline constexpr double kMaxFormatRefitPx = 0.5;

// Writes the rig; `notes` (when given) gets what the format changed (a refitted
// camera and its deviation). A camera the format cannot hold within
// kMaxFormatRefitPx is refused, saying how to calibrate for the format.
Status WriteRigFile(const std::string& path, const Rig& rig, std::vector<std::string>* notes = nullptr);
// Reads any of the three, and a MATLAB stereoParameters structure saved as JSON
// (jsonencode(toStruct(stereoParams)), see matlab_rig.h) under a .json name.
Result<Rig> ReadRigFile(const std::string& path);

}  // namespace saccade::calib
