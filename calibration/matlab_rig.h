// MATLAB stereo calibrations as rigs: the text MATLAB writes for a
// stereoParameters object with jsonencode(toStruct(stereoParams)). MATLAB's
// conventions differ from OpenCV's in three places (MathWorks' own converter,
// stereoParametersToOpenCV, applies the same): its intrinsic matrix is K
// transposed (newer releases also give K itself), its pixel centres start at
// (1, 1) so the principal point is one more than OpenCV's, and its points are
// row vectors, x2 = x1 * RotationOfCamera2 + TranslationOfCamera2, so OpenCV's R
// is the transpose. Translations are in the calibration's WorldUnits and become
// metres (millimetres and centimetres are converted; other units stay as they are).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/status.h"
#include "engine/core/rig.h"

namespace saccade::calib {

// Whether a parsed JSON document is a MATLAB stereoParameters structure.
bool IsMatlabStereoJson(const nlohmann::json& j);

// The rig of a stereoParameters structure (camera 1 = the event camera), from its
// CameraParameters1 / 2, RotationOfCamera2 and TranslationOfCamera2; errors name
// `path` and the field.
Result<Rig> RigFromMatlabJson(const nlohmann::json& j, const std::string& path);

}  // namespace saccade::calib
