#include "engine/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/parallel.h"

namespace saccade::sim {

double Luminance(const Rgb& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

Renderer::Renderer(const CameraModel& camera) : camera_(camera) {
  rays_.resize(static_cast<size_t>(camera.width()) * camera.height());
  for (int v = 0; v < camera.height(); ++v)
    for (int u = 0; u < camera.width(); ++u)
      rays_[static_cast<size_t>(v) * camera.width() + u] = camera.unproject(Eigen::Vector2d(u, v)).cast<float>();
  pixel_angle_ = static_cast<float>(1.0 / std::max(camera.fx(), camera.fy()));
}

namespace {

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  int object = -1;
  int face = 0;
  double u = 0, v = 0;
  Eigen::Vector3d normal_body = Eigen::Vector3d::Zero();
};

// Posed object for one render: body-from-world transform and its rotation.
struct Posed {
  Eigen::Matrix3d body_from_world_r;
  Eigen::Vector3d body_from_world_t;
  Eigen::Matrix3d world_from_body_r;
  Eigen::Vector3d camera_in_body;  // every ray's origin, in the body frame
};

void IntersectPlane(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double cos_min, int id, Hit* hit) {
  if (std::abs(d.z()) < 1e-12) return;
  const double t = -o.z() / d.z();
  if (t <= 1e-6 || t >= hit->t) return;
  (void)cos_min;
  hit->t = t, hit->object = id, hit->face = 0;
  hit->u = o.x() + t * d.x(), hit->v = o.y() + t * d.y();
  hit->normal_body = Eigen::Vector3d(0, 0, d.z() > 0 ? -1 : 1);
}

void IntersectRect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& size, int id, Hit* hit) {
  if (std::abs(d.z()) < 1e-12) return;
  const double t = -o.z() / d.z();
  if (t <= 1e-6 || t >= hit->t) return;
  const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
  if (x < 0 || y < 0 || x > size.x() || y > size.y()) return;
  hit->t = t, hit->object = id, hit->face = 0, hit->u = x, hit->v = y;
  hit->normal_body = Eigen::Vector3d(0, 0, d.z() > 0 ? -1 : 1);
}

void IntersectBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h, int id, Hit* hit) {
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  int axis0 = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < -h[k] || o[k] > h[k]) return;
      continue;
    }
    double a = (-h[k] - o[k]) / d[k], b = (h[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    if (a > t0) t0 = a, axis0 = k;
    t1 = std::min(t1, b);
  }
  if (t0 > t1 || t0 <= 1e-6 || t0 >= hit->t) return;
  const Eigen::Vector3d p = o + t0 * d;
  const int sign = d[axis0] > 0 ? 0 : 1;  // entering through the -axis face when moving +
  hit->t = t0, hit->object = id, hit->face = 2 * axis0 + sign;
  hit->normal_body = Eigen::Vector3d::Zero();
  hit->normal_body[axis0] = sign ? 1.0 : -1.0;
  // Face coordinates from the face's corner, metres; v points up (world y is down).
  if (axis0 == 1) {
    hit->u = p.x() + h.x(), hit->v = p.z() + h.z();
  } else {
    const int uax = axis0 == 0 ? 2 : 0;
    hit->u = p[uax] + h[uax], hit->v = h.y() - p.y();
  }
}

void IntersectSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, int id, Hit* hit) {
  const double b = o.dot(d), c = o.squaredNorm() - r * r;
  const double disc = b * b - c;
  if (disc < 0) return;
  const double t = -b - std::sqrt(disc);
  if (t <= 1e-6 || t >= hit->t) return;
  const Eigen::Vector3d p = o + t * d;
  hit->t = t, hit->object = id, hit->face = 0;
  hit->normal_body = p / r;
  hit->u = std::atan2(p.x(), p.z()) * r, hit->v = std::asin(std::clamp(-p.y() / r, -1.0, 1.0)) * r;
}

}  // namespace

namespace {

struct Sample {
  Rgb color;
  int16_t id;
  float depth;
};

// The scene posed for one time and camera: each object's transforms, and a
// bounding sphere per bounded object in the camera frame (to skip most rays cheaply).
struct PosedScene {
  std::vector<Posed> posed;
  std::vector<Eigen::Vector3d> bound_c;
  std::vector<double> bound_r2;
  Eigen::Matrix3d R;  // world_from_camera rotation
};

PosedScene PoseScene(const Scene& scene, double t, const RigidTransform& world_from_camera) {
  const size_t n_obj = scene.objects.size();
  PosedScene ps;
  ps.posed.resize(n_obj);
  ps.bound_c.resize(n_obj);
  ps.bound_r2.assign(n_obj, -1.0);
  ps.R = world_from_camera.rotation;
  const RigidTransform camera_from_world = world_from_camera.inverse();
  for (size_t i = 0; i < n_obj; ++i) {
    const Object& ob = scene.objects[i];
    const RigidTransform wb = ob.motion(t).world_from_body;
    const RigidTransform bw = wb.inverse();
    ps.posed[i] = Posed{bw.rotation, bw.translation, wb.rotation, bw.apply(world_from_camera.translation)};
    Eigen::Vector3d centre_body = Eigen::Vector3d::Zero();
    double radius = -1;
    if (ob.shape == ShapeKind::kBox) radius = ob.size.norm();
    if (ob.shape == ShapeKind::kSphere) radius = ob.size.x();
    if (ob.shape == ShapeKind::kRect) {
      centre_body = Eigen::Vector3d(ob.size.x() / 2, ob.size.y() / 2, 0);
      radius = centre_body.norm();
    }
    if (radius > 0) {
      ps.bound_c[i] = camera_from_world.apply(wb.apply(centre_body));
      ps.bound_r2[i] = radius * radius * 1.0001;
    }
  }
  return ps;
}

// The nearest hit of the camera-frame ray among all objects, or on object `only` alone.
Hit Cast(const Scene& scene, const PosedScene& ps, const Eigen::Vector3d& ray_c, const Eigen::Vector3d& d_world,
         int only = -1) {
  Hit hit;
  const size_t n_obj = scene.objects.size();
  for (size_t i = 0; i < n_obj; ++i) {
    if (only >= 0 && static_cast<int>(i) != only) continue;
    if (ps.bound_r2[i] > 0) {
      const double along = ray_c.dot(ps.bound_c[i]);
      const double off2 = ps.bound_c[i].squaredNorm() - along * along;
      if (off2 > ps.bound_r2[i] || (along < 0 && ps.bound_c[i].squaredNorm() > ps.bound_r2[i])) continue;
    }
    const Object& ob = scene.objects[i];
    const Eigen::Vector3d& o = ps.posed[i].camera_in_body;
    const Eigen::Vector3d d = ps.posed[i].body_from_world_r * d_world;
    const int id = static_cast<int>(i);
    switch (ob.shape) {
      case ShapeKind::kPlane: IntersectPlane(o, d, 0, id, &hit); break;
      case ShapeKind::kRect: IntersectRect(o, d, ob.size, id, &hit); break;
      case ShapeKind::kBox: IntersectBox(o, d, ob.size, id, &hit); break;
      case ShapeKind::kSphere: IntersectSphere(o, d, ob.size.x(), id, &hit); break;
    }
  }
  return hit;
}

}  // namespace

void Renderer::render(const Scene& scene, double t, const RigidTransform& world_from_camera, RenderTargets out) const {
  const int W = camera_.width(), H = camera_.height();
  if (out.rgb) out.rgb->create(H, W, CV_32FC3);
  if (out.luminance) out.luminance->create(H, W, CV_32FC1);
  if (out.object_id) out.object_id->create(H, W, CV_16SC1);
  if (out.depth) out.depth->create(H, W, CV_32FC1);

  const PosedScene ps = PoseScene(scene, t, world_from_camera);
  const Eigen::Matrix3d R = world_from_camera.rotation;
  const Eigen::Vector3d light = scene.light_dir.normalized();

  const auto shade = [&](const Eigen::Vector3d& ray_c) -> Sample {
    const Eigen::Vector3d d_world = R * ray_c;
    const Hit hit = Cast(scene, ps, ray_c, d_world);
    if (hit.object < 0) return Sample{scene.sky, -1, 0.0f};
    const Object& ob = scene.objects[hit.object];
    const Eigen::Vector3d n_world = ps.posed[hit.object].world_from_body_r * hit.normal_body;
    const double cos_view = std::max(0.05, std::abs(n_world.dot(d_world)));
    const double footprint = hit.t * pixel_angle_ / cos_view;
    const size_t ti = std::min(static_cast<size_t>(hit.face), ob.textures.size() - 1);
    const double sh = scene.ambient + (1 - scene.ambient) * std::max(0.0, n_world.dot(light));
    return Sample{ob.textures[ti]->at(hit.u, hit.v, footprint, t) * static_cast<float>(sh),
                  static_cast<int16_t>(hit.object), static_cast<float>(hit.t * ray_c.z() / ray_c.norm())};
  };

  // Pass 1: one ray per pixel centre. Rows cost unevenly (sky against textured
  // road), so threads take small runs of rows in turn.
  constexpr size_t kRows = 8;
  std::vector<Sample> px(static_cast<size_t>(W) * H);
  ParallelForChunks(static_cast<size_t>(H), kRows, [&](size_t r0, size_t r1) {
    for (size_t v = r0; v < r1; ++v)
      for (int u = 0; u < W; ++u) px[v * W + u] = shade(rays_[v * W + u].cast<double>());
  });
  // Pass 2: pixels on a silhouette (a neighbour sees another object) average 4
  // sub-pixel rays, as a real pixel integrates light over its area; this keeps
  // moving outlines from jumping by a whole contrast step.
  ParallelForChunks(static_cast<size_t>(H), kRows, [&](size_t r0, size_t r1) {
    for (size_t v = r0; v < r1; ++v) {
      for (int u = 0; u < W; ++u) {
        const int16_t id = px[v * W + u].id;
        const bool edge = (u > 0 && px[v * W + u - 1].id != id) || (u + 1 < W && px[v * W + u + 1].id != id) ||
                          (v > 0 && px[(v - 1) * W + u].id != id) || (v + 1 < static_cast<size_t>(H) && px[(v + 1) * W + u].id != id);
        Rgb color = px[v * W + u].color;
        if (edge) {
          color = Rgb(0, 0, 0);
          for (int k = 0; k < 4; ++k) {
            const Eigen::Vector2d sub(u + ((k & 1) ? 0.25 : -0.25), static_cast<double>(v) + ((k & 2) ? 0.25 : -0.25));
            color += shade(camera_.unproject(sub)).color * 0.25f;
          }
        }
        const int iv = static_cast<int>(v);
        if (out.rgb) out.rgb->at<cv::Vec3f>(iv, u) = color;
        if (out.luminance)
          out.luminance->at<float>(iv, u) = 0.2126f * color[0] + 0.7152f * color[1] + 0.0722f * color[2];
        if (out.object_id) out.object_id->at<int16_t>(iv, u) = id;
        if (out.depth) out.depth->at<float>(iv, u) = px[v * W + u].depth;
      }
    }
  });
}

bool ProjectObjectBox(const Object& ob, double t, const RigidTransform& world_from_camera, const CameraModel& cam,
                      cv::Rect2d* box) {
  const RigidTransform camera_from_body = world_from_camera.inverse() * ob.motion(t).world_from_body;
  std::vector<Eigen::Vector3d> pts;
  const auto edge_points = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    // Points along the 12 edges of [lo, hi] (dense, so distortion bends are covered).
    constexpr int kSteps = 16;
    for (int axis = 0; axis < 3; ++axis) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int ca = 0; ca < 2; ++ca) {
        for (int cb = 0; cb < 2; ++cb) {
          for (int s = 0; s <= kSteps; ++s) {
            Eigen::Vector3d p;
            p[axis] = lo[axis] + (hi[axis] - lo[axis]) * s / kSteps;
            p[a] = ca ? hi[a] : lo[a];
            p[b] = cb ? hi[b] : lo[b];
            pts.push_back(p);
          }
        }
      }
    }
  };
  switch (ob.shape) {
    case ShapeKind::kBox: edge_points(-ob.size, ob.size); break;
    case ShapeKind::kRect: edge_points(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(ob.size.x(), ob.size.y(), 0)); break;
    case ShapeKind::kSphere: {
      // The silhouette: points of the sphere whose normal is perpendicular to the view ray.
      const Eigen::Vector3d c = camera_from_body.translation;
      const double r = ob.size.x(), dist = c.norm();
      if (dist <= r) return false;
      const Eigen::Vector3d axis = c / dist;
      Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
      const double along = r * r / dist, rad = r * std::sqrt(1 - (r / dist) * (r / dist));
      for (int k = 0; k < 128; ++k) {
        const double a = 2 * M_PI * k / 128;
        pts.push_back(c - axis * along + (e1 * std::cos(a) + e2 * std::sin(a)) * rad * 1.0005);
      }
      break;
    }
    case ShapeKind::kPlane: return false;
  }
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  int seen = 0;
  for (const auto& p_body : pts) {
    const Eigen::Vector3d p = ob.shape == ShapeKind::kSphere ? p_body : camera_from_body.apply(p_body);
    if (p.z() <= 1e-3) continue;
    const auto px = cam.project(p);
    if (!px) continue;
    ++seen;
    // Pixel centres are at integers; a pixel covers +-0.5 around it.
    x0 = std::min(x0, px->x()), y0 = std::min(y0, px->y());
    x1 = std::max(x1, px->x()), y1 = std::max(y1, px->y());
  }
  if (seen == 0) return false;
  x0 = std::max(x0, -0.5), y0 = std::max(y0, -0.5);
  x1 = std::min(x1, cam.width() - 0.5), y1 = std::min(y1, cam.height() - 0.5);
  if (x1 <= x0 || y1 <= y0) return false;
  *box = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
  return true;
}

double ObjectVisibility(const Scene& scene, size_t object, double t, const RigidTransform& world_from_camera,
                        const CameraModel& cam, const cv::Rect2d& box, int grid) {
  if (object >= scene.objects.size() || box.width <= 0 || box.height <= 0 || grid <= 0) return 0.0;
  const PosedScene ps = PoseScene(scene, t, world_from_camera);
  const int id = static_cast<int>(object);
  int on_object = 0, seen = 0;
  for (int j = 0; j < grid; ++j) {
    for (int i = 0; i < grid; ++i) {
      const Eigen::Vector2d px(box.x + (i + 0.5) * box.width / grid, box.y + (j + 0.5) * box.height / grid);
      const Eigen::Vector3d ray_c = cam.unproject(px);
      const Eigen::Vector3d d_world = ps.R * ray_c;
      if (Cast(scene, ps, ray_c, d_world, id).object != id) continue;  // outside the object's silhouette
      ++on_object;
      if (Cast(scene, ps, ray_c, d_world).object == id) ++seen;
    }
  }
  return on_object == 0 ? 0.0 : static_cast<double>(seen) / on_object;
}

}  // namespace saccade::sim
