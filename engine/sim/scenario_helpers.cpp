#include <cmath>

#include "engine/sim/scenarios.h"

namespace saccade::sim {

CameraModel CameraWithFov(int w, int h, double hfov_deg) {
  const double f = (w / 2.0) / std::tan(hfov_deg * M_PI / 360.0);
  return CameraModel(w, h, f, f, (w - 1) / 2.0, (h - 1) / 2.0);
}

Object Ground(double y, TexturePtr tex) {
  Object o;
  o.name = "ground";
  o.shape = ShapeKind::kPlane;
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d::UnitX();
  r.col(1) = -Eigen::Vector3d::UnitZ();  // v grows backwards... u right, v = -z keeps the frame right-handed
  r.col(2) = Eigen::Vector3d::UnitY();
  o.motion = Static(Pose(Eigen::Vector3d(0, y, 0), r));
  o.textures = {std::move(tex)};
  return o;
}

Object Wall(const Eigen::Vector3d& origin, const Eigen::Vector3d& along, double length, double height, TexturePtr tex) {
  Object o;
  o.name = "wall";
  o.shape = ShapeKind::kRect;
  o.size = Eigen::Vector3d(length, height, 0);
  Eigen::Matrix3d r;
  r.col(0) = along.normalized();
  r.col(1) = Eigen::Vector3d::UnitY();
  r.col(2) = r.col(0).cross(r.col(1));
  o.motion = Static(Pose(origin, r));
  o.textures = {std::move(tex)};
  return o;
}

Object Car(const std::string& name, const Eigen::Vector3d& rear, double w, double h, double l, Rgb body,
           Motion motion, int track_id) {
  Object o;
  o.name = name;
  o.shape = ShapeKind::kBox;
  o.size = Eigen::Vector3d(w / 2, h / 2, l / 2);
  const Rgb roof = body * 0.6f, side = body * 0.85f;
  // Faces: -x, +x, -y (roof, world y is down), +y (floor), -z (rear), +z (front).
  o.textures = {Noise(0.5, side, 0.15, 7), Noise(0.5, side, 0.15, 8), Uniform(roof), Uniform(Rgb(0.05f, 0.05f, 0.05f)),
                CarRear(w, h, body), Uniform(body)};
  const Eigen::Vector3d centre = rear + Eigen::Vector3d(0, -h / 2, l / 2);
  o.motion = [motion, centre](double t) {
    MotionState s = motion(t);
    s.world_from_body.translation = s.world_from_body.translation + s.world_from_body.rotation * centre;
    return s;
  };
  o.label = "car";
  o.track_id = track_id;
  return o;
}

}  // namespace saccade::sim
