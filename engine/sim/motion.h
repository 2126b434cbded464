// Rigid motions as functions of time: pose, velocity and acceleration of a body
// (an object or a camera) at any t, so renders, ground truth and IMU samples
// all come from the same exact trajectory.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "engine/core/camera_model.h"

namespace saccade::sim {

struct MotionState {
  RigidTransform world_from_body;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();       // world frame, m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();   // world frame, m/s^2
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // body frame, rad/s
};

using Motion = std::function<MotionState(double t_s)>;

RigidTransform Pose(const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity());
// Rotation of a camera looking along `forward` with image "down" along `down` (x = down x forward).
Eigen::Matrix3d LookRotation(const Eigen::Vector3d& forward, const Eigen::Vector3d& down);

Motion Static(const RigidTransform& world_from_body);
Motion ConstantVelocity(const RigidTransform& start, const Eigen::Vector3d& velocity);
// Moves along `direction` at v0 until t_brake, then decelerates at `decel` to a stop.
Motion BrakeToStop(const RigidTransform& start, const Eigen::Vector3d& direction, double v0, double t_brake,
                   double decel);
// Slider rail: accelerates at `accel` to `v_max`, cruises, decelerates to stop after `distance` metres.
Motion SliderProfile(const RigidTransform& start, const Eigen::Vector3d& direction, double v_max, double accel,
                     double distance, double t_start);
// Thrown object: p(t) = p0 + v0 (t - t0) + g (t - t0)^2 / 2, spinning at `spin` rad/s about its z.
Motion Ballistic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& gravity, double t0,
                 double spin);
// Holds each pose for `hold_s`, then moves to the next over `move_s` (smooth-step
// in position, slerp in rotation).
Motion HoldAndMove(const std::vector<RigidTransform>& poses, double hold_s, double move_s);
// A hovering body: small sinusoidal sway around `center` (amplitude m, frequency Hz) plus constant velocity.
Motion Hover(const RigidTransform& center, const Eigen::Vector3d& amplitude_m, double freq_hz,
             const Eigen::Vector3d& velocity);

}  // namespace saccade::sim
