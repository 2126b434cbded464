// Paper 002's ego-motion compensation (its Eqs. 4-11): each event of a window
// is warped back to the window's start t0 by the mean angular rate of the IMU
// (Rodrigues) and, where depth is known, the mean linear velocity of the
// odometry; without depth the warp is rotation-only.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/core/camera_model.h"
#include "engine/core/event_span.h"
#include "engine/io/frames.h"
#include "engine/io/recording.h"
#include "engine/io/sensors.h"
#include "engine/core/rig.h"

namespace saccade::detect {

// Mean gyro rate (rad/s, body = event camera frame) of the IMU samples in
// [t0, t1]; the nearest sample's when none falls inside; zero without IMU.
Eigen::Vector3d MeanAngularRate(const std::vector<io::ImuSample>& imu, int64_t t0, int64_t t1);
// Mean odometry velocity over [t0, t1] (nearest sample when none inside),
// rotated into the body frame by the odometry's orientation; zero without odometry.
Eigen::Vector3d MeanBodyVelocity(const std::vector<io::OdometrySample>& odom, int64_t t0, int64_t t1);

// Depth maps of a depth camera re-projected into the event camera's pixels
// (metres, 0 = unknown): each depth pixel's 3-D point is moved through the rig
// and splatted with a z-buffer, then single-pixel holes are filled from their
// neighbours. The map of the depth frame nearest in time is kept until another
// frame is nearer.
class EventFrameDepth {
 public:
  // `depth_camera` is the rig's RGB camera (the depth camera of paper 002's rig).
  EventFrameDepth(std::unique_ptr<io::FrameSource> frames, const Rig& rig, double scale_m = 0.001);
  // The depth map (CV_32F, event camera size) for time t, or an empty Mat.
  Result<cv::Mat> at(int64_t t_us);

 private:
  std::unique_ptr<io::FrameSource> frames_;
  Rig rig_;
  double scale_m_;
  size_t index_ = static_cast<size_t>(-1);
  cv::Mat map_;
};

// Converts a depth image of `depth_cam` into the event camera's pixels.
cv::Mat ReprojectDepth(const cv::Mat& depth_m, const CameraModel& depth_cam, const CameraModel& event_cam,
                       const RigidTransform& depth_from_event);

struct WarpedEvent {
  float x = 0, y = 0;  // position at t0, pixels
  int64_t t_us = 0;
};

class EgoMotionWarper {
 public:
  explicit EgoMotionWarper(const CameraModel& event_camera);
  // Warps `events` (t >= t0) to t0. `depth` may be empty (rotation only);
  // pixels without depth are warped by rotation only too. `translate` = false
  // ignores the velocity (paper 002's Falanga baseline). Events leaving the image are dropped.
  void Warp(const EventSpan& events, int64_t t0, const Eigen::Vector3d& omega, const Eigen::Vector3d& velocity,
            const cv::Mat& depth, bool translate, std::vector<WarpedEvent>* out) const;

 private:
  CameraModel cam_;
  std::vector<Eigen::Vector3f> bearing_;  // K^-1 (x, y, 1) per pixel
};

}  // namespace saccade::detect
