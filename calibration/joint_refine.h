// Joint refinement of a radtan stereo calibration (Ceres): both cameras'
// intrinsics (fx, fy, cx, cy, k1, k2, p1, p2, k3), every board pose in the first
// camera and the second camera's pose relative to the first, against all corners
// of both cameras at once, with a Huber loss. OpenCV's stereoCalibrate with fixed
// intrinsics gives the start; refining everything together lets each camera's
// views inform the other's intrinsics through the rigid extrinsics. A second fit
// weights each view by its accuracy in the first (weight_views).
//
// Uncertainty: the covariance of the estimate (Ceres, dense SVD) scaled by the
// residual variance sigma^2 = sum r^2 / (residuals - free parameters), both of the
// weighted problem.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/core/status.h"

namespace saccade::calib {

struct JointRefineOptions {
  // Huber's scale: only gross corner errors (a misdetection) lose weight; sub-pixel
  // noise stays least squares (1 px pulled the OpenCV samples' T_z by 6 % of the
  // baseline through one poor pair, and raised the RMS).
  double huber_px = 3.0;
  int max_iterations = 100;
  double first_weight = 1.0, second_weight = 1.0;  // of each camera's residuals in the fit
  // A second fit with each view's corners weighted by the inverse of their RMS in
  // the first (relative to the camera's pooled RMS): corners are noisier in some
  // views than in others (in a blinking board's event views 3-4x, far boards
  // against near ones), and equal weights let the noisy views pull the weakly
  // determined parameters (the event camera's principal point, and with it the
  // rig's rotation). Views below the floor count as at the floor.
  bool weight_views = true;
  double view_rms_floor_px = 0.02;
  bool fix_k3 = false;
  bool zero_tangential = false;
};

struct JointRefineResult {
  cv::Mat K1, D1, K2, D2;               // CV_64F, D 1x5 (k1 k2 p1 p2 k3)
  cv::Mat R, T;                         // x2 = R x1 + T
  std::vector<cv::Vec3d> rvecs, tvecs;  // board to first camera, per view
  std::vector<double> first_view_weights, second_view_weights;  // per view (empty: not weighted)
  double start_rms_px = 0, rms_px = 0;  // pooled over both cameras' corners
  int iterations = 0;
  // Standard deviations: per camera fx fy cx cy k1 k2 p1 p2 k3; the extrinsics as
  // rotation about x, y, z (degrees) and translation (board units).
  std::array<double, 9> first_std{}, second_std{};
  std::array<double, 3> rotation_std_deg{}, translation_std{};
  bool covariance_ok = false;
};

// objects[i], p1[i], p2[i]: the board's corners and their images in view pair i.
Result<JointRefineResult> RefineStereoJoint(const std::vector<std::vector<cv::Point3f>>& objects,
                                            const std::vector<std::vector<cv::Point2f>>& p1,
                                            const std::vector<std::vector<cv::Point2f>>& p2, const cv::Mat& K1,
                                            const cv::Mat& D1, const cv::Mat& K2, const cv::Mat& D2, const cv::Mat& R,
                                            const cv::Mat& T, const std::vector<cv::Vec3d>& rvecs1,
                                            const std::vector<cv::Vec3d>& tvecs1, const JointRefineOptions& options = {});

}  // namespace saccade::calib
