// What users inspect after a calibration, beside its RMS figures: each view's
// corners against their reprojection (residual vectors), how well the corners
// cover each image, whether the rectified pairs share rows, and for an event +
// RGB rig where a plane-induced transfer lands the event pixels in the RGB
// image and how far it errs for points off that plane (the parallax bound).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/calibrate.h"
#include "engine/detect/box_transfer.h"
#include "engine/core/rig.h"

namespace saccade::calib {

struct ViewResiduals {
  std::string name;
  std::vector<cv::Point2f> detected, reprojected;  // per corner, the board's row-major order
  double rms_px = 0;
};

// The views of `mono` (by name, from `views`) reprojected through its camera and poses.
std::vector<ViewResiduals> Residuals(const MonoResult& mono, const std::vector<CornerView>& views,
                                     const CheckerboardOptions& board);

// Corners per cell of a cells_x x cells_y grid over the image (CV_32S).
cv::Mat CoverageMap(const std::vector<CornerView>& views, cv::Size image, int cells_x, int cells_y);
// Fraction of the grid's cells holding at least one corner.
double CoverageFraction(const cv::Mat& coverage);

// Mean |y_first - y_second| of the pairs' corners after stereo rectification
// (0 for a perfect rig). Pairs are views at the same index with corners in both.
double RectifiedRowErrorPx(const StereoResult& stereo, const std::vector<CornerView>& first,
                           const std::vector<CornerView>& second);

// Both views rectified side by side into the first camera's size each, with
// horizontal lines every 24 rows: the eye checks that a corner lies on the same row
// in both (MATLAB's "Show Rectified"). The images may be scaled copies of the
// cameras' images (their width over the camera's width is the scale); 8-bit grey or BGR.
cv::Mat RectifiedPair(const StereoResult& stereo, const cv::Mat& first, const cv::Mat& second);

// Where each event-camera pixel lands in the RGB image through `plane` (CV_32FC2,
// the event camera's size; NaN where it does not land in front of the RGB camera).
cv::Mat TransferMap(const Rig& rig, const detect::BoxTransfer& plane);

// The largest error, over a grid of event pixels, of transferring a point at
// `point_depth_m` through `plane` instead of through its true depth.
double ParallaxPx(const Rig& rig, const detect::BoxTransfer& plane, double point_depth_m);

}  // namespace saccade::calib
