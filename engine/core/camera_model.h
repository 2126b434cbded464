// CameraModel: a pinhole camera with radial-tangential (OpenCV / Kalibr "radtan")
// or equidistant (OpenCV fisheye / Kalibr "equidistant") distortion.
//
// Coordinates: pixel (u, v) with (0, 0) at the centre of the top-left pixel;
// normalised image coordinates (x, y) = (X/Z, Y/Z) of the undistorted ray.
// Rigid transforms between cameras are written `b_from_a`, meaning
// x_in_b = R * x_in_a + t (see RigidTransform below).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/status.h"

namespace cv {
class Mat;
}

namespace saccade {

enum class DistortionModel {
  kNone,         // ideal pinhole
  kRadTan,       // k1, k2, p1, p2, k3 (OpenCV order)
  kEquidistant,  // k1, k2, k3, k4 on theta (OpenCV fisheye)
};

const char* DistortionModelName(DistortionModel m);  // "none", "radtan", "equidistant"
std::optional<DistortionModel> ParseDistortionModel(const std::string& name);

class CameraModel {
 public:
  CameraModel() = default;
  CameraModel(int width, int height, double fx, double fy, double cx, double cy,
              DistortionModel model = DistortionModel::kNone, std::vector<double> coeffs = {});

  // A pinhole camera with the principal point at the image centre and the given focal length.
  static CameraModel Ideal(int width, int height, double focal_px);

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  DistortionModel distortion_model() const { return model_; }
  // radtan: {k1, k2, p1, p2, k3}; equidistant: {k1, k2, k3, k4}; none: empty.
  const std::vector<double>& distortion_coeffs() const { return coeffs_; }
  Eigen::Matrix3d K() const;

  // Checks geometry, focal lengths and coefficient count.
  Status Check() const;

  // Normalised undistorted (x, y) -> normalised distorted.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy) const;
  // Inverse of distort() by Newton iterations (converges to ~1e-15 in the usable field of view).
  Eigen::Vector2d undistort(const Eigen::Vector2d& xy_distorted) const;

  // Camera-frame point -> pixel. Empty for points behind a radtan/pinhole camera
  // (Z <= 0); the equidistant model also images points beyond 90 degrees.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam) const;
  // Pixel -> unit-length bearing vector in the camera frame.
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel) const;
  // Distorted pixel -> pixel of the same ray in the ideal pinhole camera with this K.
  Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& pixel) const;
  std::vector<Eigen::Vector2d> undistort_pixels(const std::vector<Eigen::Vector2d>& pixels) const;

  // Remap tables (CV_32FC1 x and y) that turn a distorted image into the ideal
  // pinhole image with camera matrix new_K (default: K()), through OpenCV.
  void undistortion_maps(cv::Mat* map_x, cv::Mat* map_y,
                         const std::optional<Eigen::Matrix3d>& new_K = std::nullopt) const;

  // OpenCV camera matrix (3x3 CV_64F) and distortion vector (1xN CV_64F).
  cv::Mat cv_K() const;
  cv::Mat cv_dist() const;

  friend bool operator==(const CameraModel& a, const CameraModel& b);

 private:
  int width_ = 0;
  int height_ = 0;
  double fx_ = 1, fy_ = 1, cx_ = 0, cy_ = 0;
  DistortionModel model_ = DistortionModel::kNone;
  std::vector<double> coeffs_;
};

// x_in_b = rotation * x_in_a + translation, for a transform named b_from_a.
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // metres unless stated

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  RigidTransform inverse() const;
  // (this * other) maps x by other first: c_from_a = c_from_b * b_from_a.
  RigidTransform operator*(const RigidTransform& other) const;
  Eigen::Matrix4d matrix() const;
};

// JSON form (Kalibr-like): {"width", "height", "intrinsics": [fx, fy, cx, cy],
// "distortion_model": "radtan", "distortion_coeffs": [...]}.
void to_json(nlohmann::json& j, const CameraModel& c);
Result<CameraModel> CameraModelFromJson(const nlohmann::json& j);

}  // namespace saccade
