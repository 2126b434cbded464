// The row caster against the one-ray caster: the same objects at the same
// distances, to the bit, on every built-in scenario's scene and on rays that
// graze or miss every kind of shape.
#include "engine/sim/ray_cast.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "engine/sim/scenarios.h"

namespace saccade::sim {
namespace {

uint64_t Bits(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof(b));
  return b;
}

// Casts every ray both ways; returns how many rays met an object (and adds those
// that met a box to *box_rays).
int ExpectRowsMatchCast(const Scene& scene, const PosedScene& ps, const std::vector<Eigen::Vector3f>& rays,
                        int* box_rays = nullptr) {
  RowCast row;
  std::vector<float> x, y, z;
  for (const Eigen::Vector3f& r : rays) x.push_back(r.x()), y.push_back(r.y()), z.push_back(r.z());
  row.set_rays(x.data(), y.data(), z.data(), rays.size());
  CastRow(scene, ps, &row);
  int hits = 0;
  for (size_t k = 0; k < rays.size(); ++k) {
    const Eigen::Vector3d ray = rays[k].cast<double>();
    const Eigen::Vector3d w = Rotate(ps.R, ray);
    const Hit hit = Cast(scene, ps, ray, w);
    EXPECT_EQ(row.object[k], hit.object) << "ray " << k;
    if (hit.object >= 0) {
      EXPECT_EQ(Bits(row.t[k]), Bits(hit.t)) << "ray " << k << ": " << row.t[k] << " against " << hit.t;
      const Hit h = row.hit(scene, ps, k);
      EXPECT_EQ(h.face, hit.face) << "ray " << k;
      EXPECT_EQ(Bits(h.u), Bits(hit.u)) << "ray " << k;
      EXPECT_EQ(Bits(h.v), Bits(hit.v)) << "ray " << k;
      for (int c = 0; c < 3; ++c) EXPECT_EQ(Bits(h.normal_body[c]), Bits(hit.normal_body[c])) << "ray " << k;
      ++hits;
    }
  }
  // Runs of rays on one plane or rectangle, finished four at a time, against the one-ray path.
  std::vector<double> u(rays.size()), v(rays.size()), fp(rays.size());
  std::vector<uint8_t> down(rays.size());
  const double angle = 1.0 / 900;
  for (size_t k = 0; k < rays.size();) {
    const int64_t id = row.object[k];
    size_t e = k + 1;
    while (e < rays.size() && row.object[e] == id) ++e;
    if (id >= 0 && (scene.objects[id].shape == ShapeKind::kPlane || scene.objects[id].shape == ShapeKind::kRect)) {
      PlaneRun(ps, static_cast<int>(id), row, k, e, angle, u.data(), v.data(), fp.data(), down.data());
      for (size_t j = k; j < e; ++j) {
        const Hit h = row.hit(scene, ps, j);
        const Eigen::Vector3d w(row.wx[j], row.wy[j], row.wz[j]);
        const Eigen::Vector3d n = Rotate(ps.posed[id].world_from_body_r, h.normal_body);
        EXPECT_EQ(Bits(u[j]), Bits(h.u)) << "ray " << j;
        EXPECT_EQ(Bits(v[j]), Bits(h.v)) << "ray " << j;
        EXPECT_EQ(down[j] != 0, h.normal_body.z() < 0) << "ray " << j;
        EXPECT_EQ(Bits(fp[j]), Bits(h.t * angle / std::max(0.05, std::abs(Dot(n, w))))) << "ray " << j;
      }
    }
    if (id >= 0 && scene.objects[id].shape == ShapeKind::kBox) {
      Eigen::Vector3d normals[6];
      BoxNormals(ps.posed[id], normals);
      BoxRun(ps, static_cast<int>(id), scene.objects[id].size, normals, row, k, e, angle, u.data(), v.data(), fp.data(),
             down.data());
      if (box_rays) *box_rays += static_cast<int>(e - k);
      for (size_t j = k; j < e; ++j) {
        const Hit h = row.hit(scene, ps, j);
        const Eigen::Vector3d w(row.wx[j], row.wy[j], row.wz[j]);
        const Eigen::Vector3d n = Rotate(ps.posed[id].world_from_body_r, h.normal_body);
        EXPECT_EQ(down[j], h.face) << "ray " << j;
        EXPECT_EQ(Bits(u[j]), Bits(h.u)) << "ray " << j;
        EXPECT_EQ(Bits(v[j]), Bits(h.v)) << "ray " << j;
        EXPECT_EQ(Bits(fp[j]), Bits(h.t * angle / std::max(0.05, std::abs(Dot(n, w))))) << "ray " << j;
        for (int c = 0; c < 3; ++c) EXPECT_EQ(Bits(normals[h.face][c]), Bits(n[c])) << "ray " << j;
      }
    }
    k = e;
  }
  return hits;
}

TEST(RayCast, RowsMatchTheOneRayCasterOnEveryScenario) {
  int scenes = 0, box_rays = 0;
  for (const auto& scenario : Scenarios()) {
    ScenarioParams params;
    params.seed = 3;
    auto spec = scenario->build(params);
    ASSERT_TRUE(spec.ok()) << scenario->name();
    ASSERT_TRUE(ApplyCommonOptions(params, &*spec).ok());
    for (const CameraModel& cam : {spec->rig.event_camera, spec->rig.rgb_camera}) {
      // Every 7th row of the image, at four times of the sequence.
      std::vector<Eigen::Vector3f> rays;
      for (int v = 0; v < cam.height(); v += 7)
        for (int u = 0; u < cam.width(); ++u) rays.push_back(cam.unproject(Eigen::Vector2d(u, v)).cast<float>());
      for (double f : {0.05, 0.35, 0.7, 0.98}) {
        const double t = f * spec->duration_s;
        const RigidTransform pose = spec->event_camera_motion(t).world_from_body;
        const PosedScene ps = PoseScene(spec->scene, t, pose);
        const int hits = ExpectRowsMatchCast(spec->scene, ps, rays, &box_rays);
        EXPECT_GT(hits, static_cast<int>(rays.size() / 10)) << scenario->name() << " t " << t;
        ++scenes;
      }
    }
  }
  EXPECT_EQ(scenes, 8 * static_cast<int>(Scenarios().size()));
  EXPECT_GT(box_rays, 10000);  // cars, the car rear near the stop, parked cars
}

TEST(RayCast, RowsMatchOnGrazingAndAxisParallelRays) {
  Scene scene;
  Object plane;
  plane.shape = ShapeKind::kPlane;
  plane.motion = [](double) { return MotionState{}; };
  plane.textures = {Uniform(Rgb(1, 1, 1))};
  Object rect = plane;
  rect.shape = ShapeKind::kRect;
  rect.size = Eigen::Vector3d(2, 1, 0);
  rect.motion = [](double) {
    MotionState s;
    s.world_from_body.translation = Eigen::Vector3d(-1, -0.5, 3);
    return s;
  };
  Object box = rect;
  box.shape = ShapeKind::kBox;
  box.size = Eigen::Vector3d(0.5, 0.5, 0.5);
  box.motion = [](double t) {
    MotionState s;
    s.world_from_body.translation = Eigen::Vector3d(0.2, 0, 2 + t);
    return s;
  };
  Object ball = box;
  ball.shape = ShapeKind::kSphere;
  ball.size = Eigen::Vector3d(0.3, 0, 0);
  ball.motion = [](double) {
    MotionState s;
    s.world_from_body.translation = Eigen::Vector3d(-0.4, 0.1, 1.5);
    return s;
  };
  for (const Object& o : {plane, rect, box, ball}) scene.objects.push_back(o);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> d(-1.2f, 1.2f);
  std::vector<Eigen::Vector3f> rays;
  for (int k = 0; k < 4000; ++k) rays.push_back(Eigen::Vector3f(d(rng), d(rng), 1).normalized());
  // Axis-parallel and exactly grazing directions (the slab and plane tests' zero cases).
  for (const Eigen::Vector3f& r : {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 1, 0), Eigen::Vector3f(0, 0, 1),
                                   Eigen::Vector3f(0, 0, -1), Eigen::Vector3f(-1, 0, 0), Eigen::Vector3f(0.6f, 0.8f, 0)})
    rays.push_back(r);
  for (double t : {0.0, 0.5}) {
    RigidTransform pose;
    pose.translation = Eigen::Vector3d(0.05, 0.02, t - 0.3);
    // In front of the plane at t = 0 (every forward ray meets something), behind it at 0.5.
    const PosedScene ps = PoseScene(scene, t, pose);
    EXPECT_GT(ExpectRowsMatchCast(scene, ps, rays), t == 0.0 ? 3000 : 300);
    // The same rays from a camera inside the box (every slab's origin test).
    pose.translation = Eigen::Vector3d(0.2, 0, 2 + t);
    EXPECT_GT(ExpectRowsMatchCast(scene, PoseScene(scene, t, pose), rays), 300);
  }
}

}  // namespace
}  // namespace saccade::sim
