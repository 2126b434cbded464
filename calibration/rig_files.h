// Rig files in the formats calibration users move between: Saccade's rig JSON,
// OpenCV's stereo YAML (M1 D1 M2 D2 R T E F, as stereo_calib writes), and Kalibr's
// camchain YAML (cam0 / cam1 with T_cn_cnm1). The first camera of a pair is
// Saccade's event camera, the second its RGB camera, and every format's transform
// is the same one: x_second = R x_first + T (OpenCV's R, T; Kalibr's T_cn_cnm1;
// Saccade's rgb_from_event).
#pragma once

#include <string>

#include "engine/core/status.h"
#include "engine/session/rig.h"

namespace saccade::calib {

enum class RigFormat { kSaccadeJson, kOpenCvYaml, kKalibrCamchain };

// By name: *.json -> Saccade; *camchain*.yaml / *.yml -> Kalibr; other *.yaml / *.yml -> OpenCV.
Result<RigFormat> RigFormatOf(const std::string& path);

Status WriteRigFile(const std::string& path, const Rig& rig);
// Reads any of the three, and a MATLAB stereoParameters structure saved as JSON
// (jsonencode(toStruct(stereoParams)), see matlab_rig.h) under a .json name.
Result<Rig> ReadRigFile(const std::string& path);

}  // namespace saccade::calib
