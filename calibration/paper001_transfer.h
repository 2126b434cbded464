// Paper 001's depth-free projection of event pixels into the RGB image
// (Sealy Phelan et al., Sensors 2025, Sec. 3.1.2-3.1.3, Eqs. 3-6), as the paper
// states it, beside the two transfers Saccade uses otherwise:
//
//   Eq. 4: per calibration view i, the "division" of the extrinsics of one camera by
//          the other's, M_i = [r1 r2 t]_rgb,i * [r1 r2 t]_event,i ^-1 (MATLAB's
//          mrdivide; [R t] of a planar board reduces to its columns r1 r2 t);
//   Eq. 5: M = the element-wise mean of the M_i (with each element's standard deviation);
//   Eq. 6: [x_rgb y_rgb 1]^T = K_rgb * M * K_event^-1 * [x_event y_event 1]^T,
//          the scale s1 / s2 taken as 1 (the paper measured 1.0 +- 0.01) and no
//          lens distortion, so x_rgb, y_rgb are read off the product without a division.
//
// The paper prints M in MATLAB's row-vector layout (its 0.257 is the translation
// term in row 3, column 1); here M is in the column-vector layout of the equation
// above, so the paper's matrix is this one transposed.
//
// The other two: the plane-induced homography through the board plane of each view
// (the transfer at the pattern's own depth), and the infinite homography
// K_rgb R K_event^-1 with distortion (a point at infinity), whose error is the
// parallax of the pattern's depth.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/core/status.h"
#include "engine/core/rig.h"

namespace saccade::calib {

struct Paper001Matrix {
  Eigen::Matrix3d mean = Eigen::Matrix3d::Identity();  // Eq. 5, column-vector layout
  Eigen::Matrix3d std = Eigen::Matrix3d::Zero();       // per element, over the views (n - 1)
  int views = 0;
};

// [r1 r2 t] of a board pose (board-to-camera), the board at Z = 0.
Eigen::Matrix3d PlanarExtrinsics(const cv::Vec3d& rvec, const cv::Vec3d& tvec);

// Eqs. 4-5 over the views' planar extrinsics of both cameras (same order).
Result<Paper001Matrix> Paper001AverageMatrix(const std::vector<Eigen::Matrix3d>& event_extrinsics,
                                             const std::vector<Eigen::Matrix3d>& rgb_extrinsics);

// Eq. 6 for one event pixel; `normalise` divides by the third component instead of
// taking s1 / s2 = 1 (not the paper's form; for comparison).
cv::Point2d Paper001Transfer(const Eigen::Matrix3d& K_rgb, const Eigen::Matrix3d& M, const Eigen::Matrix3d& K_event,
                             const cv::Point2d& event_px, bool normalise = false);

struct TransferError {
  double mean_px = 0, rms_px = 0;  // over every corner of every pair
};

struct TransferFigures {
  TransferError paper001, paper001_normalised, plane, infinite_homography;
  Paper001Matrix matrix;
  size_t corners = 0;
};

// All transfers evaluated on the same corners: event corners of each pair carried
// to the RGB image and compared with the RGB corners found there.
Result<TransferFigures> EvaluateTransfers(const Rig& rig, const std::vector<std::vector<cv::Point2f>>& event_corners,
                                          const std::vector<std::vector<cv::Point2f>>& rgb_corners,
                                          const std::vector<cv::Point3f>& board_points);

}  // namespace saccade::calib
