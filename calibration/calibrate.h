// Mono and stereo calibration from checkerboard views, on OpenCV's solvers, with
// the figures users judge a calibration by: RMS and per-view errors (OpenCV's
// definitions, see below), standard deviations, outlier views, epipolar error.
//
// Errors: mono RMS = sqrt(sum |e|^2 / N_points), mean = sum |e| / N_points; stereo RMS pools both cameras,
// sqrt(sum(|e1|^2 + |e2|^2) / (2 N_points)); a view's error is the RMS of its
// corners. Outlier views: error above median + k * 1.4826 * MAD (k = 3) and above
// both 0.5 px and twice the median; they are proposed, not removed. A stereo
// calibration proposes pairs by their pooled error; each camera's own proposals
// stay in its MonoResult. Stereo (radtan, aspect free): OpenCV's stereoCalibrate
// with the mono intrinsics held gives the start of a joint refinement of both
// cameras, all poses and the extrinsics (Ceres, Huber loss); the stereo figures
// are the refinement's. It runs with at least kMinJointPairs pairs.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/board.h"
#include "calibration/corners.h"
#include "engine/core/camera_model.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"

namespace saccade::calib {

constexpr size_t kMinJointPairs = 10;

struct MonoOptions {
  DistortionModel model = DistortionModel::kRadTan;
  bool fix_aspect = false;
  bool fix_k3 = false;
  bool zero_tangential = false;
  // Stereo: the joint refinement weights each view by its inverse RMS (JointRefineOptions::weight_views).
  bool weight_views = true;
};

// InvalidArgument when an option does not apply to the model (the equidistant
// model has no k3 of the radius, aspect-ratio constraint or tangential terms).
Status CheckModelOptions(const MonoOptions& opt);

struct MonoResult {
  CameraModel camera;
  double rms_px = 0;
  std::vector<std::string> views;      // names of the views used
  std::vector<double> per_view_rms_px;
  // Mean reprojection error, sum |e| / N_points (MATLAB's and paper 001's figure), and per view.
  double mean_px = 0;
  std::vector<double> per_view_mean_px;
  std::vector<double> intrinsics_std;  // OpenCV's order: fx fy cx cy k1 k2 p1 p2 k3 ... (equidistant: fx fy cx cy k1..k4)
  std::vector<cv::Vec3d> rvecs, tvecs; // board_to_camera per view
  std::vector<std::string> outlier_views;
};

struct StereoResult {
  MonoResult first, second;            // each camera's own calibration and its figures
  // The cameras of the rig: the joint refinement's (radtan), else the mono ones.
  CameraModel first_camera, second_camera;
  RigidTransform second_from_first;    // x2 = R x1 + T, board units
  bool joint_refined = false;          // by RefineStereoJoint (joint_refine.h)
  double opencv_rms_px = 0;            // OpenCV's stereoCalibrate with the mono intrinsics held
  // Standard deviations of the joint refinement (0 without it): per camera fx fy cx
  // cy k1 k2 p1 p2 k3, the extrinsics' rotation about x, y, z (degrees) and translation.
  std::array<double, 9> first_std{}, second_std{};
  std::array<double, 3> rotation_std_deg{}, translation_std{};
  // The joint refinement's weight of each pair's corners per camera (empty: equal weights).
  std::vector<double> first_view_weights, second_view_weights;
  double rms_px = 0;
  std::vector<std::string> pairs;      // the first camera's view names
  std::vector<double> per_view_rms_px; // per pair, both cameras pooled
  double epipolar_px = 0;              // mean point-to-epiline distance, both directions averaged
  std::vector<std::string> outlier_views;
};

// Views without corners are skipped (their names go in `skipped` if given).
Result<MonoResult> CalibrateMono(const std::vector<CornerView>& views, const CheckerboardOptions& board,
                                 const MonoOptions& options = {}, std::vector<std::string>* skipped = nullptr);

// Pairs are views at the same index; a pair is used when both views have corners.
// Progress is reported per stage (each camera, the stereo start, the joint fit).
Result<StereoResult> CalibrateStereo(const std::vector<CornerView>& first, const std::vector<CornerView>& second,
                                     const CheckerboardOptions& board, const MonoOptions& options = {},
                                     std::vector<std::string>* skipped = nullptr, const Progress& progress = Progress());

// The names of the values above OutlierThreshold: median + k * 1.4826 * MAD,
// floor_px and twice the median (infinite with fewer than 3 values).
double OutlierThreshold(const std::vector<double>& errors, double k = 3.0, double floor_px = 0.5);
std::vector<std::string> OutlierViews(const std::vector<std::string>& names, const std::vector<double>& errors,
                                      double k = 3.0, double floor_px = 0.5);

}  // namespace saccade::calib
