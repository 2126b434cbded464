#include "engine/detect/ego_motion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace saccade::detect {

namespace {

template <typename Sample, typename Value>
Eigen::Vector3d MeanOver(const std::vector<Sample>& s, int64_t t0, int64_t t1, Value value) {
  if (s.empty()) return Eigen::Vector3d::Zero();
  auto lo = std::lower_bound(s.begin(), s.end(), t0, [](const Sample& a, int64_t t) { return a.t_us < t; });
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (auto it = lo; it != s.end() && it->t_us <= t1; ++it, ++n) sum += value(*it);
  if (n > 0) return sum / n;
  // None inside: the sample nearest the window's middle.
  const int64_t mid = t0 + (t1 - t0) / 2;
  auto near = std::lower_bound(s.begin(), s.end(), mid, [](const Sample& a, int64_t t) { return a.t_us < t; });
  if (near == s.end() || (near != s.begin() && mid - std::prev(near)->t_us < near->t_us - mid)) near = std::prev(near);
  return value(*near);
}

}  // namespace

Eigen::Vector3d MeanAngularRate(const std::vector<io::ImuSample>& imu, int64_t t0, int64_t t1) {
  return MeanOver(imu, t0, t1, [](const io::ImuSample& s) {
    return Eigen::Vector3d(s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]);
  });
}

Eigen::Vector3d MeanBodyVelocity(const std::vector<io::OdometrySample>& odom, int64_t t0, int64_t t1) {
  return MeanOver(odom, t0, t1, [](const io::OdometrySample& s) {
    return Eigen::Vector3d(s.orientation.conjugate() * s.velocity_m_s);
  });
}

cv::Mat ReprojectDepth(const cv::Mat& depth_m, const CameraModel& depth_cam, const CameraModel& event_cam,
                       const RigidTransform& depth_from_event) {
  cv::Mat out(event_cam.height(), event_cam.width(), CV_32F, cv::Scalar(0));
  const RigidTransform event_from_depth = depth_from_event.inverse();
  const Eigen::Matrix3d Kd_inv = depth_cam.K().inverse();
  const Eigen::Matrix3d Ke = event_cam.K();
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* row = depth_m.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const double d = row[u];
      if (!(d > 0) || !std::isfinite(d)) continue;
      const Eigen::Vector3d X = event_from_depth.apply(d * (Kd_inv * Eigen::Vector3d(u, v, 1)));
      if (X.z() <= 1e-6) continue;
      const Eigen::Vector3d p = Ke * X;
      const int x = static_cast<int>(std::lround(p.x() / p.z())), y = static_cast<int>(std::lround(p.y() / p.z()));
      if (x < 0 || y < 0 || x >= out.cols || y >= out.rows) continue;
      float& z = out.at<float>(y, x);
      if (z == 0 || X.z() < z) z = static_cast<float>(X.z());
    }
  }
  // Holes left where the depth camera is coarser or the view differs: the
  // smallest known depth of the 3x3 neighbourhood.
  cv::Mat filled = out.clone();
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      if (out.at<float>(y, x) > 0) continue;
      float best = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = y + dy, xx = x + dx;
          if (yy < 0 || xx < 0 || yy >= out.rows || xx >= out.cols) continue;
          const float z = out.at<float>(yy, xx);
          if (z > 0 && (best == 0 || z < best)) best = z;
        }
      filled.at<float>(y, x) = best;
    }
  return filled;
}

EventFrameDepth::EventFrameDepth(std::unique_ptr<io::FrameSource> frames, const Rig& rig, double scale_m)
    : frames_(std::move(frames)), rig_(rig), scale_m_(scale_m) {}

Result<cv::Mat> EventFrameDepth::at(int64_t t_us) {
  if (!frames_ || frames_->size() == 0) return cv::Mat();
  const size_t i = frames_->nearest(t_us);
  if (i == index_) return map_;
  auto raw = frames_->read(i);
  if (!raw.ok()) return raw.status();
  auto metres = io::DepthMeters(*raw, scale_m_);
  if (!metres.ok()) return metres.status();
  map_ = ReprojectDepth(*metres, rig_.rgb_camera, rig_.event_camera, rig_.rgb_from_event);
  index_ = i;
  return map_;
}

EgoMotionWarper::EgoMotionWarper(const CameraModel& cam) : cam_(cam) {
  bearing_.resize(static_cast<size_t>(cam.width()) * static_cast<size_t>(cam.height()));
  for (int y = 0; y < cam.height(); ++y)
    for (int x = 0; x < cam.width(); ++x)
      bearing_[static_cast<size_t>(y) * static_cast<size_t>(cam.width()) + static_cast<size_t>(x)] =
          Eigen::Vector3f(static_cast<float>((x - cam.cx()) / cam.fx()), static_cast<float>((y - cam.cy()) / cam.fy()), 1.0f);
}

void EgoMotionWarper::Warp(const EventSpan& events, int64_t t0, const Eigen::Vector3d& omega, const Eigen::Vector3d& velocity,
                           const cv::Mat& depth, bool translate, std::vector<WarpedEvent>* out) const {
  out->clear();
  out->reserve(events.size());
  if (events.empty()) return;
  const int w = cam_.width(), h = cam_.height();
  const float fx = static_cast<float>(cam_.fx()), fy = static_cast<float>(cam_.fy());
  const float cx = static_cast<float>(cam_.cx()), cy = static_cast<float>(cam_.cy());
  const bool use_depth = translate && !depth.empty() && velocity.squaredNorm() > 0;
  // The camera at t relative to t0: R = exp([omega] dt), centre v dt. A static
  // point seen as X at t was at R X + v dt at t0. Rotations are tabulated per
  // 100 us of dt (0.1 mrad at 1 rad/s).
  constexpr int64_t kBinUs = 100;
  const int64_t span = events.back().t_us - t0;
  std::vector<Eigen::Matrix3f> rot(static_cast<size_t>(std::max<int64_t>(span, 0) / kBinUs + 2));
  for (size_t b = 0; b < rot.size(); ++b) {
    const double dt = (static_cast<double>(b) + 0.5) * kBinUs * 1e-6;
    const double angle = omega.norm() * dt;
    rot[b] = Eigen::Matrix3f::Identity();
    if (angle > 0) rot[b] = Eigen::AngleAxisd(angle, omega.normalized()).toRotationMatrix().cast<float>();
  }
  const Eigen::Vector3f vel = velocity.cast<float>();
  for (const Event& e : events) {
    if (e.x >= w || e.y >= h || e.t_us < t0) continue;
    const size_t pix = static_cast<size_t>(e.y) * static_cast<size_t>(w) + e.x;
    const float dt = static_cast<float>(e.t_us - t0) * 1e-6f;
    const Eigen::Matrix3f& R = rot[static_cast<size_t>((e.t_us - t0) / kBinUs)];
    Eigen::Vector3f X = bearing_[pix];
    if (use_depth) {
      const float d = depth.at<float>(e.y, e.x);
      X = d > 0 ? Eigen::Vector3f(R * (X * d) + vel * dt) : Eigen::Vector3f(R * X);
    } else {
      X = R * X;
    }
    if (X.z() <= 1e-6f) continue;
    const float x = fx * X.x() / X.z() + cx, y = fy * X.y() / X.z() + cy;
    if (x < 0 || y < 0 || x > static_cast<float>(w - 1) || y > static_cast<float>(h - 1)) continue;
    out->push_back({x, y, e.t_us});
  }
}

}  // namespace saccade::detect
