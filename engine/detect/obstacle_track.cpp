#include "engine/detect/obstacle_track.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace saccade::detect {

std::optional<double> MeanDepthInBox(const cv::Mat& depth_m, const cv::Rect2d& box, double fraction) {
  if (depth_m.empty()) return std::nullopt;
  const cv::Rect r = cv::Rect(cv::Point(static_cast<int>(std::floor(box.x)), static_cast<int>(std::floor(box.y))),
                              cv::Point(static_cast<int>(std::ceil(box.x + box.width)), static_cast<int>(std::ceil(box.y + box.height)))) &
                     cv::Rect(0, 0, depth_m.cols, depth_m.rows);
  std::vector<float> d;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x)
      if (const float v = depth_m.at<float>(y, x); v > 0) d.push_back(v);
  if (d.empty()) return std::nullopt;
  const size_t keep = std::max<size_t>(1, static_cast<size_t>(std::ceil(std::clamp(fraction, 0.0, 1.0) * static_cast<double>(d.size()))));
  if (keep < d.size()) std::nth_element(d.begin(), d.begin() + static_cast<long>(keep) - 1, d.end());
  double sum = 0;
  const float limit = *std::max_element(d.begin(), d.begin() + static_cast<long>(keep));
  size_t n = 0;
  for (float v : d)
    if (v <= limit && n < keep) sum += v, ++n;
  return sum / static_cast<double>(n);
}

Eigen::Vector3d BackProjectCentre(const CameraModel& cam, const cv::Rect2d& box, double d) {
  const double u = box.x + box.width / 2, v = box.y + box.height / 2;
  return d * Eigen::Vector3d((u - cam.cx()) / cam.fx(), (v - cam.cy()) / cam.fy(), 1.0);
}

ConstantVelocityKalman::ConstantVelocityKalman(double process_noise, double measurement_noise)
    : q_(process_noise), r_(measurement_noise) {}

void ConstantVelocityKalman::Init(int64_t t_us, const Eigen::Vector3d& p) {
  t_us_ = t_us;
  x_.head<3>() = p;
  x_.tail<3>().setZero();
  P_.setZero();
  P_.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * r_;
  P_.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 100.0;  // velocity unknown: (10 m/s)^2
}

void ConstantVelocityKalman::Update(int64_t t_us, const Eigen::Vector3d& z) {
  const double dt = std::max(0.0, static_cast<double>(t_us - t_us_) * 1e-6);
  t_us_ = t_us;
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Identity();
  A.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * dt;
  // Q of a white-acceleration model with density q.
  Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
  Q.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * (q_ * dt * dt * dt / 3);
  Q.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * (q_ * dt * dt / 2);
  Q.bottomLeftCorner<3, 3>() = Q.topRightCorner<3, 3>();
  Q.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * (q_ * dt);
  x_ = A * x_;                  // prior, Eq. 33
  P_ = A * P_ * A.transpose() + Q;  // Eq. 36
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H.leftCols<3>() = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d S = H * P_ * H.transpose() + Eigen::Matrix3d::Identity() * r_;
  const Eigen::Matrix<double, 6, 3> K = P_ * H.transpose() * S.inverse();  // Eq. 31
  x_ += K * (z - H * x_);                                                   // Eq. 29
  P_ = (Eigen::Matrix<double, 6, 6>::Identity() - K * H) * P_;              // Eq. 32
}

Eigen::Vector3d RepulsiveForce(const RepulsiveField& f, const Eigen::Vector3d& drone, const Eigen::Vector3d& obstacle,
                               const Eigen::Vector3d& v) {
  const Eigen::Vector3d away = drone - obstacle;
  const double eta = away.norm();
  if (eta > f.eta0 || eta <= 0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d theta = away;
  if (v.norm() > 1e-6) {
    const Eigen::Vector3d u = v.normalized();
    const Eigen::Vector3d perp = away - away.dot(u) * u;
    if (perp.norm() > 1e-6 * eta) {
      theta = perp;
    } else {
      // Heading straight at the drone: any perpendicular direction; take the one
      // closest to the camera's x axis.
      theta = u.cross(Eigen::Vector3d::UnitY());
      if (theta.norm() < 1e-6) theta = u.cross(Eigen::Vector3d::UnitX());
    }
  }
  return f.k_r * (1 - std::pow(eta / f.eta0, f.gamma)) * theta.normalized();
}

ObstacleTracker::ObstacleTracker(const CameraModel& cam, const std::vector<io::OdometrySample>* odometry, TrackerParams p)
    : cam_(cam), odom_(odometry), p_(p) {}

std::optional<TrackedObstacle> ObstacleTracker::Add(int64_t t_us, const cv::Rect2d& box, const cv::Mat& depth_m) {
  const auto d = MeanDepthInBox(depth_m, box, p_.depth_fraction);
  if (!d) return std::nullopt;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  if (odom_ && !odom_->empty()) {
    auto it = std::lower_bound(odom_->begin(), odom_->end(), t_us, [](const io::OdometrySample& s, int64_t t) { return s.t_us < t; });
    if (it == odom_->end() || (it != odom_->begin() && t_us - std::prev(it)->t_us < it->t_us - t_us)) it = std::prev(it);
    R = it->orientation.toRotationMatrix();
    c = it->position_m;
  }
  const Eigen::Vector3d p_world = R * BackProjectCentre(cam_, box, *d) + c;
  const bool joins = active_ && t_us - last_t_ <= p_.max_gap_us &&
                     (kf_.position() + kf_.velocity() * (static_cast<double>(t_us - last_t_) * 1e-6) - p_world).norm() <= p_.max_jump_m;
  if (joins) {
    kf_.Update(t_us, p_world);
  } else {
    kf_.Init(t_us, p_world);
    id_ = next_id_++;
    active_ = true;
  }
  last_t_ = t_us;
  TrackedObstacle o;
  o.t_us = t_us;
  o.track_id = id_;
  o.box = box;
  o.depth_m = *d;
  o.position_world = kf_.position();
  o.velocity_world = kf_.velocity();
  o.command = RepulsiveForce(p_.field, c, o.position_world, o.velocity_world);
  return o;
}

}  // namespace saccade::detect
