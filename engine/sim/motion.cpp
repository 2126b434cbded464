#include "engine/sim/motion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace saccade::sim {

RigidTransform Pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& r) {
  RigidTransform t;
  t.rotation = r;
  t.translation = p;
  return t;
}

Eigen::Matrix3d LookRotation(const Eigen::Vector3d& forward, const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d x = down.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;  // world_from_camera rotation
}

Motion Static(const RigidTransform& p) {
  return [p](double) {
    MotionState s;
    s.world_from_body = p;
    return s;
  };
}

Motion ConstantVelocity(const RigidTransform& start, const Eigen::Vector3d& v) {
  return [start, v](double t) {
    MotionState s;
    s.world_from_body = start;
    s.world_from_body.translation += v * t;
    s.velocity = v;
    return s;
  };
}

Motion BrakeToStop(const RigidTransform& start, const Eigen::Vector3d& dir, double v0, double t_brake, double decel) {
  const Eigen::Vector3d d = dir.normalized();
  const double t_stop = t_brake + v0 / decel;
  return [=](double t) {
    MotionState s;
    s.world_from_body = start;
    double x, v, a;
    if (t <= t_brake) {
      x = v0 * t, v = v0, a = 0;
    } else if (t <= t_stop) {
      const double tau = t - t_brake;
      x = v0 * t_brake + v0 * tau - 0.5 * decel * tau * tau, v = v0 - decel * tau, a = -decel;
    } else {
      const double tau = t_stop - t_brake;
      x = v0 * t_brake + v0 * tau - 0.5 * decel * tau * tau, v = 0, a = 0;
    }
    s.world_from_body.translation += d * x;
    s.velocity = d * v;
    s.acceleration = d * a;
    return s;
  };
}

Motion SliderProfile(const RigidTransform& start, const Eigen::Vector3d& dir, double vmax, double accel,
                     double distance, double t_start) {
  const Eigen::Vector3d d = dir.normalized();
  double ta = vmax / accel;                 // time to reach vmax
  double da = 0.5 * accel * ta * ta;        // distance while accelerating
  if (2 * da > distance) {                  // triangular profile
    ta = std::sqrt(distance / accel);
    da = distance / 2;
    vmax = accel * ta;
  }
  const double tc = (distance - 2 * da) / vmax;  // cruise time
  return [=](double t_abs) {
    const double t = t_abs - t_start;
    MotionState s;
    s.world_from_body = start;
    double x, v, a;
    if (t <= 0) {
      x = 0, v = 0, a = 0;
    } else if (t < ta) {
      x = 0.5 * accel * t * t, v = accel * t, a = accel;
    } else if (t < ta + tc) {
      x = da + vmax * (t - ta), v = vmax, a = 0;
    } else if (t < 2 * ta + tc) {
      const double u = t - ta - tc;
      x = da + vmax * tc + vmax * u - 0.5 * accel * u * u, v = vmax - accel * u, a = -accel;
    } else {
      x = distance, v = 0, a = 0;
    }
    s.world_from_body.translation += d * x;
    s.velocity = d * v;
    s.acceleration = d * a;
    return s;
  };
}

Motion Ballistic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& g, double t0,
                 double spin) {
  return [=](double t) {
    const double u = t - t0;
    MotionState s;
    s.world_from_body.rotation = Eigen::AngleAxisd(spin * u, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.world_from_body.translation = p0 + v0 * u + 0.5 * g * u * u;
    s.velocity = v0 + g * u;
    s.acceleration = g;
    s.angular_velocity = Eigen::Vector3d(0, 0, spin);
    return s;
  };
}

Motion HoldAndMove(const std::vector<RigidTransform>& poses, double hold, double move) {
  const double cycle = hold + move;
  return [=](double t) {
    MotionState s;
    const double c = std::max(0.0, t) / cycle;
    size_t i = static_cast<size_t>(std::floor(c));
    if (i >= poses.size() - 1) {
      s.world_from_body = poses.back();
      return s;
    }
    const double in = t - i * cycle;
    if (in <= hold) {
      s.world_from_body = poses[i];
      return s;
    }
    const double u = (in - hold) / move;                  // 0..1
    const double w = u * u * (3 - 2 * u);                 // smooth step
    const double dw = 6 * u * (1 - u) / move;             // dw/dt
    const double ddw = (6 - 12 * u) / (move * move);      // d2w/dt2
    const Eigen::Vector3d p0 = poses[i].translation, p1 = poses[i + 1].translation;
    const Eigen::Quaterniond q0(poses[i].rotation), q1(poses[i + 1].rotation);
    const Eigen::Quaterniond q = q0.slerp(w, q1);
    s.world_from_body.rotation = q.toRotationMatrix();
    s.world_from_body.translation = p0 + (p1 - p0) * w;
    s.velocity = (p1 - p0) * dw;
    s.acceleration = (p1 - p0) * ddw;
    const Eigen::AngleAxisd rel(q0.conjugate() * q1);     // body-frame rotation from pose i to i + 1
    s.angular_velocity = rel.axis() * rel.angle() * dw;
    return s;
  };
}

Motion Hover(const RigidTransform& center, const Eigen::Vector3d& amp, double f, const Eigen::Vector3d& v) {
  return [=](double t) {
    const double w = 2 * M_PI * f;
    MotionState s;
    s.world_from_body = center;
    const Eigen::Vector3d phase(0.0, 1.3, 2.1);
    Eigen::Vector3d p, vel, acc;
    for (int k = 0; k < 3; ++k) {
      p[k] = amp[k] * std::sin(w * t + phase[k]);
      vel[k] = amp[k] * w * std::cos(w * t + phase[k]);
      acc[k] = -amp[k] * w * w * std::sin(w * t + phase[k]);
    }
    s.world_from_body.translation += p + v * t;
    s.velocity = vel + v;
    s.acceleration = acc;
    return s;
  };
}

}  // namespace saccade::sim
