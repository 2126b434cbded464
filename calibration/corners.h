// Checkerboard corners in one image: OpenCV's sector-based detector
// (findChessboardCornersSB) with a flag fallback, or the classic detector refined
// by cornerSubPix, or both in turn. A board with an even and an odd count is
// symmetric under a half turn, so a detector may start from either end: stereo
// calibration makes the order of each pair agree (CalibrateStereo).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibration/board.h"
#include "engine/core/status.h"

namespace saccade::calib {

enum class Detector { kSectorBased, kClassic, kAuto };  // "sb", "classic", "auto" (sb, then classic)
const char* DetectorName(Detector d);
std::optional<Detector> ParseDetector(const std::string& name);

struct CornerView {
  std::string name;                  // e.g. the image's file name
  cv::Size image_size;
  bool found = false;
  std::vector<cv::Point2f> corners;  // row-major as CheckerboardOptions::corner_positions()
  std::string detector;              // which detector found them
  double sharpness_px = 0;           // OpenCV's edge-width estimate (smaller is sharper; 0 if unknown)
};

// How the sector-based detector's corners are refined: by cornerSubPix on the
// image's grey levels (camera images), or by the detector's own CALIB_CB_ACCURACY
// pass (binary images such as blink masks, whose two levels give cornerSubPix's
// gradient fit nothing to work with: on the event views of calibration-rig it
// erred by 0.49 px RMS against 0.19 px).
enum class CornerRefinement { kSubPix, kSectorBased };

// The smallest distance between neighbouring corners of a row-major board, px.
double SmallestCornerSpacing(const std::vector<cv::Point2f>& corners, const cv::Size& pattern);

// 8-bit grey or colour image.
CornerView DetectCorners(const cv::Mat& image, const CheckerboardOptions& board, Detector detector,
                         const std::string& name = std::string(),
                         CornerRefinement refinement = CornerRefinement::kSubPix);

// Reads and detects every image; an unreadable image is an error naming it.
Result<std::vector<CornerView>> DetectCornersInFiles(const std::vector<std::string>& paths,
                                                     const CheckerboardOptions& board, Detector detector);

}  // namespace saccade::calib
