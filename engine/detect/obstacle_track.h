// Paper 002 Section 4: an obstacle's 3-D position from its box and the depth
// map (mean depth over the box, Eq. 20-22), a constant-velocity Kalman filter
// for its velocity (Eqs. 25-36), association of detections across windows by
// their gap in time and space, and the artificial repulsive field (Eq. 37) as
// the command a drone would follow.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "engine/core/camera_model.h"
#include "engine/io/sensors.h"

namespace saccade::detect {

// The obstacle's depth d_o: the mean of the known depths inside the box
// (metres; 0 = unknown) that lie in its nearest `fraction`. fraction 1 is the
// paper's mean over the box; a box drawn around a ball also holds the wall
// behind it, so the default keeps the nearest 30 %. nullopt without depth.
std::optional<double> MeanDepthInBox(const cv::Mat& depth_m, const cv::Rect2d& box, double fraction = 1.0);
// The box centre at depth d in the camera frame: d * K^-1 (u_c, v_c, 1).
Eigen::Vector3d BackProjectCentre(const CameraModel& cam, const cv::Rect2d& box, double depth_m);

// State x = (p, v) in R^6, A = [I dt I; 0 I], z = p, H = [I 0].
class ConstantVelocityKalman {
 public:
  ConstantVelocityKalman(double process_noise = 4.0, double measurement_noise = 0.05);  // (m/s^2)^2 density, m^2
  void Init(int64_t t_us, const Eigen::Vector3d& p);
  void Update(int64_t t_us, const Eigen::Vector3d& z);  // predicts to t, then corrects
  const Eigen::Matrix<double, 6, 1>& state() const { return x_; }
  Eigen::Vector3d position() const { return x_.head<3>(); }
  Eigen::Vector3d velocity() const { return x_.tail<3>(); }
  const Eigen::Matrix<double, 6, 6>& covariance() const { return P_; }

 private:
  double q_, r_;
  int64_t t_us_ = 0;
  Eigen::Matrix<double, 6, 1> x_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> P_ = Eigen::Matrix<double, 6, 6>::Identity();
};

struct RepulsiveField {
  double k_r = 1.0;    // gain
  double gamma = 2.0;  // > 1
  double eta0 = 3.0;   // range, m
};
// F = k_r (1 - (eta / eta0)^gamma) theta for eta <= eta0, else 0, where theta
// is the unit vector from the obstacle's path towards the drone, perpendicular
// to the obstacle's velocity (the direction away from the obstacle when it is
// still or heading straight at the drone).
Eigen::Vector3d RepulsiveForce(const RepulsiveField& f, const Eigen::Vector3d& drone, const Eigen::Vector3d& obstacle,
                               const Eigen::Vector3d& obstacle_velocity);

struct TrackedObstacle {
  int64_t t_us = 0;
  int track_id = 0;
  cv::Rect2d box;
  double depth_m = 0;
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();  // filtered
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d command = Eigen::Vector3d::Zero();  // repulsive force on the drone
};

struct TrackerParams {
  int64_t max_gap_us = 200000;  // a detection joins the track when within this time ...
  double max_jump_m = 1.5;      // ... and this distance of its prediction
  double depth_fraction = 0.3;  // see MeanDepthInBox
  RepulsiveField field;
};

// Feeds detections (in time order) to tracks. The camera's world pose at the
// detection comes from the odometry (nearest sample; identity without).
class ObstacleTracker {
 public:
  ObstacleTracker(const CameraModel& cam, const std::vector<io::OdometrySample>* odometry, TrackerParams p = {});
  std::optional<TrackedObstacle> Add(int64_t t_us, const cv::Rect2d& box, const cv::Mat& depth_m);

 private:
  CameraModel cam_;
  const std::vector<io::OdometrySample>* odom_;
  TrackerParams p_;
  ConstantVelocityKalman kf_;
  bool active_ = false;
  int64_t last_t_ = 0;
  int next_id_ = 1, id_ = 0;
};

}  // namespace saccade::detect
