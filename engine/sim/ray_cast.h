// Exact ray casting of a Scene's shapes, for the renderer: the nearest hit of
// one ray (Cast), and the nearest object of a row of rays at a time (CastRow),
// which finds the same objects at the same distances with branch-free loops
// over the rays, vectorised (AVX2 when the CPU has it).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/sim/scene.h"

namespace saccade::sim {

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  int object = -1;
  int face = 0;
  double u = 0, v = 0;
  Eigen::Vector3d normal_body = Eigen::Vector3d::Zero();
};

// One object posed for a render: body-from-world transform and its rotation.
struct Posed {
  Eigen::Matrix3d body_from_world_r;
  Eigen::Vector3d body_from_world_t;
  Eigen::Matrix3d world_from_body_r;
  Eigen::Vector3d camera_in_body;  // every ray's origin, in the body frame
};

// The scene posed for one time and camera: each object's transforms, and a
// bounding sphere per bounded object in the camera frame (to skip most rays cheaply).
struct PosedScene {
  std::vector<Posed> posed;
  std::vector<Eigen::Vector3d> bound_c;
  std::vector<double> bound_c2;  // bound_c's squared norm
  std::vector<double> bound_r2;  // squared radius, < 0 for unbounded objects
  Eigen::Matrix3d R;             // world_from_camera rotation
};

PosedScene PoseScene(const Scene& scene, double t, const RigidTransform& world_from_camera);

// m * v. The sums are written out in the order in which Eigen's fixed-size
// product rounds them under GCC (rows 0 and 1 left to right, row 2 right to
// left), so that the scalar and the vectorised casters agree to the bit on every
// compiler and the sequences generated before they existed are unchanged.
inline Eigen::Vector3d Rotate(const Eigen::Matrix3d& m, const Eigen::Vector3d& v) {
  return Eigen::Vector3d((m(0, 0) * v.x() + m(0, 1) * v.y()) + m(0, 2) * v.z(),
                         (m(1, 0) * v.x() + m(1, 1) * v.y()) + m(1, 2) * v.z(),
                         m(2, 0) * v.x() + (m(2, 1) * v.y() + m(2, 2) * v.z()));
}

// a . b, summed left to right (as Eigen does).
inline double Dot(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a.x() * b.x() + a.y() * b.y()) + a.z() * b.z();
}

// The nearest hit of the camera-frame ray (world direction d_world = R ray_c)
// among all objects, or on object `only` alone.
Hit Cast(const Scene& scene, const PosedScene& ps, const Eigen::Vector3d& ray_c, const Eigen::Vector3d& d_world,
         int only = -1);

// The rays of one image row and, after CastRow, the nearest object each meets
// (-1: none), its distance along the ray and, for boxes, the axis of the face it
// enters. Structure of arrays, so the loops over the rays vectorise.
// The camera-frame rays are doubles (set_ray) or floats: a renderer's table of
// float rays is read where it is (set_rays) or gathered (set_rays_at), without a
// conversion, since a float widens to double exactly in the arithmetic.
struct RowCast {
  std::vector<double> rx, ry, rz;  // camera-frame ray, where set by set_ray
  std::vector<float> gx, gy, gz;   // the rays gathered by set_rays_at
  const float* fx = nullptr;       // the float rays (set_rays, set_rays_at); null: rx, ry, rz
  const float* fy = nullptr;
  const float* fz = nullptr;
  std::vector<double> wx, wy, wz;  // world-frame direction, Rotate(R, ray)
  std::vector<double> t;
  std::vector<int64_t> object;
  std::vector<int64_t> axis;
  std::vector<int64_t> scratch;
  size_t size() const { return t.size(); }
  // Sizes every array for n rays; the rays are then to be set (set_rays, set_rays_at or set_ray).
  void resize(size_t n);
  // The rays are (x[k], y[k], z[k]), k < n, read from there (which must outlive the casts).
  void set_rays(const float* x, const float* y, const float* z, size_t n);
  // Sets rays [offset, offset + n) to (x[k], y[k], z[k]), copied; the size stays.
  void set_rays_at(size_t offset, const float* x, const float* y, const float* z, size_t n);
  // Sets ray k, after resize; the rays set so are the doubles rx, ry, rz.
  void set_ray(size_t k, const Eigen::Vector3d& ray) {
    rx[k] = ray.x(), ry[k] = ray.y(), rz[k] = ray.z();
  }
  // Camera-frame ray k.
  Eigen::Vector3d ray(size_t k) const {
    return fx ? Eigen::Vector3d(fx[k], fy[k], fz[k]) : Eigen::Vector3d(rx[k], ry[k], rz[k]);
  }
  // Ray k's whole Hit, as Cast gives it.
  Hit hit(const Scene& scene, const PosedScene& ps, size_t k) const;
};

// Fills `row` for its camera-frame rays: each one's nearest object
// and distance are exactly Cast's (the same arithmetic, the same order, the same ties).
void CastRow(const Scene& scene, const PosedScene& ps, RowCast* row);

// The world normals of a plane or rectangle's two sides, whose body-frame normals
// are (0, 0, -1) (down) and (0, 0, 1) (up): Rotate's values, as a hit's normal gets them.
struct PlaneNormals {
  Eigen::Vector3d down, up;
  explicit PlaneNormals(const Posed& posed);
};

// For rays [k0, k1) of `row`, which all met the plane or rectangle `object`:
// each one's face coordinates u, v, its footprint t * pixel_angle / max(0.05,
// |n . d|) (n the world normal of the side it sees, d its world direction) and
// which side that is (down[k]: the side whose body-frame normal is -z). The values
// of RowCast::hit and the renderer's, four rays at a time with AVX2.
void PlaneRun(const PosedScene& ps, int object, const RowCast& row, size_t k0, size_t k1, double pixel_angle,
              double* u, double* v, double* footprint, uint8_t* down);

// For rays [k0, k1) of `row`, which all met the box `object` of half extents
// `half`: each one's face (Hit::face), face coordinates u, v and footprint t *
// pixel_angle / max(0.05, |n . d|), n the world normal of its face (`normals`,
// per face: Rotate(world_from_body, the face's body-frame normal)). The values of
// RowCast::hit and the renderer's, without a Hit per ray.
void BoxRun(const PosedScene& ps, int object, const Eigen::Vector3d& half, const Eigen::Vector3d normals[6],
            const RowCast& row, size_t k0, size_t k1, double pixel_angle, double* u, double* v, double* footprint,
            uint8_t* face);

// The world normals of a box's faces in Hit::face order (2 * axis + 1: the face
// whose body-frame normal is +axis).
void BoxNormals(const Posed& posed, Eigen::Vector3d normals[6]);

}  // namespace saccade::sim
