#include "engine/sim/ray_cast.h"

#include <algorithm>
#include <cmath>

#include "engine/core/cpu_dispatch.h"
#include "engine/core/small_copy.h"

#if SACCADE_X86_DISPATCH
#include <immintrin.h>
#endif

namespace saccade::sim {

namespace {

// The rest of a hit at distance t on the plane z = 0 of the body frame.
void PlaneHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t, int id, Hit* hit) {
  hit->t = t, hit->object = id, hit->face = 0;
  hit->u = o.x() + t * d.x(), hit->v = o.y() + t * d.y();
  hit->normal_body = Eigen::Vector3d(0, 0, d.z() > 0 ? -1 : 1);
}

// The face (Hit::face) and face coordinates of a hit at distance t0 on a box of
// half extents h, entered through a face normal to axis0.
inline int BoxFace(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h, double t0, int axis0,
                   double* u, double* v) {
  const Eigen::Vector3d p = o + t0 * d;
  const int sign = d[axis0] > 0 ? 0 : 1;  // entering through the -axis face when moving +
  // Face coordinates from the face's corner, metres; v points up (world y is down).
  if (axis0 == 1) {
    *u = p.x() + h.x(), *v = p.z() + h.z();
  } else {
    const int uax = axis0 == 0 ? 2 : 0;
    *u = p[uax] + h[uax], *v = h.y() - p.y();
  }
  return 2 * axis0 + sign;
}

// The body-frame normal of box face f (Hit::face): -axis for even f, +axis for odd.
inline Eigen::Vector3d BoxFaceNormal(int f) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[f / 2] = (f & 1) ? 1.0 : -1.0;
  return n;
}

// The rest of a hit at distance t0 on a box of half extents h, entered through a face normal to axis0.
void BoxHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& h, double t0, int axis0, int id,
            Hit* hit) {
  hit->t = t0, hit->object = id;
  hit->face = BoxFace(o, d, h, t0, axis0, &hit->u, &hit->v);
  hit->normal_body = BoxFaceNormal(hit->face);
}

void IntersectPlane(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int id, Hit* hit) {
  if (std::abs(d.z()) < 1e-12) return;
  const double t = -o.z() / d.z();
  if (t <= 1e-6 || t >= hit->t) return;
  PlaneHit(o, d, t, id, hit);
}

void IntersectRect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& size, int id, Hit* hit) {
  if (std::abs(d.z()) < 1e-12) return;
  const double t = -o.z() / d.z();
  if (t <= 1e-6 || t >= hit->t) return;
  const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
  if (x < 0 || y < 0 || x > size.x() || y > size.y()) return;
  PlaneHit(o, d, t, id, hit);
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
  BoxHit(o, d, h, t0, axis0, id, hit);
}

void IntersectSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, int id, Hit* hit) {
  const double b = Dot(o, d), c = Dot(o, o) - r * r;
  const double disc = b * b - c;
  if (disc < 0) return;
  const double t = -b - std::sqrt(disc);
  if (t <= 1e-6 || t >= hit->t) return;
  const Eigen::Vector3d p = o + t * d;
  hit->t = t, hit->object = id, hit->face = 0;
  hit->normal_body = p / r;
  hit->u = std::atan2(p.x(), p.z()) * r, hit->v = std::asin(std::clamp(-p.y() / r, -1.0, 1.0)) * r;
}

// Whether the ray misses object i's bounding sphere (never for unbounded objects).
bool OutsideBound(const PosedScene& ps, size_t i, const Eigen::Vector3d& ray_c) {
  if (ps.bound_r2[i] <= 0) return false;
  const double along = Dot(ray_c, ps.bound_c[i]);
  const double off2 = ps.bound_c2[i] - along * along;
  return off2 > ps.bound_r2[i] || (along < 0 && ps.bound_c2[i] > ps.bound_r2[i]);
}

}  // namespace

PosedScene PoseScene(const Scene& scene, double t, const RigidTransform& world_from_camera) {
  const size_t n_obj = scene.objects.size();
  PosedScene ps;
  ps.posed.resize(n_obj);
  ps.bound_c.resize(n_obj);
  ps.bound_c2.assign(n_obj, 0.0);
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
      ps.bound_c2[i] = Dot(ps.bound_c[i], ps.bound_c[i]);
      ps.bound_r2[i] = radius * radius * 1.0001;
    }
  }
  return ps;
}

Hit Cast(const Scene& scene, const PosedScene& ps, const Eigen::Vector3d& ray_c, const Eigen::Vector3d& d_world,
         int only) {
  Hit hit;
  const size_t n_obj = scene.objects.size();
  for (size_t i = 0; i < n_obj; ++i) {
    if (only >= 0 && static_cast<int>(i) != only) continue;
    if (OutsideBound(ps, i, ray_c)) continue;
    const Object& ob = scene.objects[i];
    const Eigen::Vector3d& o = ps.posed[i].camera_in_body;
    const Eigen::Vector3d d = Rotate(ps.posed[i].body_from_world_r, d_world);
    const int id = static_cast<int>(i);
    switch (ob.shape) {
      case ShapeKind::kPlane: IntersectPlane(o, d, id, &hit); break;
      case ShapeKind::kRect: IntersectRect(o, d, ob.size, id, &hit); break;
      case ShapeKind::kBox: IntersectBox(o, d, ob.size, id, &hit); break;
      case ShapeKind::kSphere: IntersectSphere(o, d, ob.size.x(), id, &hit); break;
    }
  }
  return hit;
}

void RowCast::resize(size_t n) {
  for (auto* a : {&rx, &ry, &rz, &wx, &wy, &wz, &t}) a->resize(n);
  for (auto* a : {&object, &axis, &scratch}) a->resize(n);
  fx = fy = fz = nullptr;
}

Hit RowCast::hit(const Scene& scene, const PosedScene& ps, size_t k) const {
  Hit h;
  const int id = static_cast<int>(object[k]);
  if (id < 0) return h;
  const Object& ob = scene.objects[id];
  const Eigen::Vector3d& o = ps.posed[id].camera_in_body;
  const Eigen::Vector3d w(wx[k], wy[k], wz[k]);
  const Eigen::Vector3d d = Rotate(ps.posed[id].body_from_world_r, w);
  switch (ob.shape) {
    case ShapeKind::kPlane:
    case ShapeKind::kRect: PlaneHit(o, d, t[k], id, &h); break;
    case ShapeKind::kBox: BoxHit(o, d, ob.size, t[k], static_cast<int>(axis[k]), id, &h); break;
    case ShapeKind::kSphere:
      return Cast(scene, ps, ray(k), w, id);
  }
  return h;
}

namespace {

// Each ray's world direction, Rotate(m, ray) in its order. The arrays as restrict
// parameters: the compiler vectorises the loop only when told this way that the
// outputs alias no input.
template <typename R>
inline __attribute__((always_inline)) void WorldDirections(
    const Eigen::Matrix3d& m, size_t n, const R* __restrict cx, const R* __restrict cy,
    const R* __restrict cz, double* __restrict ox, double* __restrict oy, double* __restrict oz) {
  const double m00 = m(0, 0), m01 = m(0, 1), m02 = m(0, 2), m10 = m(1, 0), m11 = m(1, 1), m12 = m(1, 2);
  const double m20 = m(2, 0), m21 = m(2, 1), m22 = m(2, 2);
  for (size_t k = 0; k < n; ++k) {
    ox[k] = (m00 * cx[k] + m01 * cy[k]) + m02 * cz[k];
    oy[k] = (m10 * cx[k] + m11 * cy[k]) + m12 * cz[k];
    oz[k] = m20 * cx[k] + (m21 * cy[k] + m22 * cz[k]);
  }
}

// The first and last rays [k0, k1) with a live flag set, within [k0, k1); most of a
// row is often not live, so four flags are tested at a time.
inline __attribute__((always_inline)) void LiveRange(const int64_t* __restrict live, size_t* k0, size_t* k1) {
  size_t a = *k0, b = *k1;
  while (a + 4 <= b && !(live[a] | live[a + 1] | live[a + 2] | live[a + 3])) a += 4;
  while (a < b && !live[a]) ++a;
  while (b >= a + 4 && !(live[b - 1] | live[b - 2] | live[b - 3] | live[b - 4])) b -= 4;
  while (b > a && !live[b - 1]) --b;
  *k0 = a, *k1 = b;
}

// The loops below restate the intersections above for many rays at once: every
// value each ray depends on is computed by the same operations in the same order,
// and every test is the same comparison, so the nearest object and its distance
// are Cast's to the bit; only the branches became selects.
template <typename R>
inline __attribute__((always_inline)) void CastRowBody(const Scene& scene, const PosedScene& ps,
                                                       size_t n, const R* __restrict rx,
                                                       const R* __restrict ry,
                                                       const R* __restrict rz, RowCast* row) {
  WorldDirections(ps.R, n, rx, ry, rz, row->wx.data(), row->wy.data(), row->wz.data());
  const double* __restrict wx = row->wx.data();
  const double* __restrict wy = row->wy.data();
  const double* __restrict wz = row->wz.data();
  double* __restrict best = row->t.data();
  int64_t* __restrict object = row->object.data();
  int64_t* __restrict entered = row->axis.data();
  int64_t* __restrict live = row->scratch.data();
  for (size_t k = 0; k < n; ++k) {
    best[k] = std::numeric_limits<double>::infinity();
    object[k] = -1;
  }
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& ob = scene.objects[i];
    const int64_t id = static_cast<int64_t>(i);
    // Rays the bounding sphere does not rule out; the first and last of them bound the loops.
    size_t k0 = 0, k1 = n;
    // Seen from inside its bounding sphere (c2 <= r2), an object rules out no ray: then
    // off2 = c2 - along^2 <= c2 <= r2, so the test below passes every ray.
    const bool bounded = ps.bound_r2[i] > 0 && ps.bound_c2[i] > ps.bound_r2[i];
    if (bounded) {
      const double cx = ps.bound_c[i].x(), cy = ps.bound_c[i].y(), cz = ps.bound_c[i].z();
      const double c2 = ps.bound_c2[i], r2 = ps.bound_r2[i];
      for (size_t k = 0; k < n; ++k) {
        const double along = (rx[k] * cx + ry[k] * cy) + rz[k] * cz;
        const double off2 = c2 - along * along;
        live[k] = !((off2 > r2) | ((along < 0) & (c2 > r2)));
      }
      LiveRange(live, &k0, &k1);
      if (k0 == k1) continue;
    } else {
      for (size_t k = 0; k < n; ++k) live[k] = 1;
    }
    const Eigen::Matrix3d& m = ps.posed[i].body_from_world_r;
    const double m00 = m(0, 0), m01 = m(0, 1), m02 = m(0, 2), m10 = m(1, 0), m11 = m(1, 1), m12 = m(1, 2);
    const double m20 = m(2, 0), m21 = m(2, 1), m22 = m(2, 2);
    const Eigen::Vector3d& o = ps.posed[i].camera_in_body;
    const double ox = o.x(), oy = o.y(), oz = o.z();
    switch (ob.shape) {
      case ShapeKind::kPlane:
      case ShapeKind::kRect: {
        const bool rect = ob.shape == ShapeKind::kRect;
        const double sx = ob.size.x(), sy = ob.size.y();
        // t = -oz / dz > 1e-6 needs oz and dz of opposite signs, neither zero; rays
        // with both >= 0 or both <= 0 are ruled out first, without the division (the
        // ground above the horizon, a wall the ray points away from). A NaN passes
        // both tests, as it does the loop's.
        for (size_t k = k0; k < k1; ++k) {
          const double dz = m20 * wx[k] + (m21 * wy[k] + m22 * wz[k]);
          const bool same_side = ((oz >= 0) & (dz >= 0)) | ((oz <= 0) & (dz <= 0));
          live[k] = live[k] & static_cast<int64_t>(!same_side);
        }
        LiveRange(live, &k0, &k1);
        for (size_t k = k0; k < k1; ++k) {
          const double dx = (m00 * wx[k] + m01 * wy[k]) + m02 * wz[k];
          const double dy = (m10 * wx[k] + m11 * wy[k]) + m12 * wz[k];
          const double dz = m20 * wx[k] + (m21 * wy[k] + m22 * wz[k]);
          const double t = -oz / dz;
          const double x = ox + t * dx, y = oy + t * dy;
          const bool inside = !rect | !((x < 0) | (y < 0) | (x > sx) | (y > sy));
          const bool take = (live[k] != 0) & !(std::abs(dz) < 1e-12) & !((t <= 1e-6) | (t >= best[k])) & inside;
          best[k] = take ? t : best[k];
          object[k] = take ? id : object[k];
        }
        break;
      }
      case ShapeKind::kBox: {
        const double hx = ob.size.x(), hy = ob.size.y(), hz = ob.size.z();
        const bool out_x = ox < -hx || ox > hx, out_y = oy < -hy || oy > hy, out_z = oz < -hz || oz > hz;
        const double lx = -hx - ox, ly = -hy - oy, lz = -hz - oz, ux = hx - ox, uy = hy - oy, uz = hz - oz;
        for (size_t k = k0; k < k1; ++k) {
          const double dx = (m00 * wx[k] + m01 * wy[k]) + m02 * wz[k];
          const double dy = (m10 * wx[k] + m11 * wy[k]) + m12 * wz[k];
          const double dz = m20 * wx[k] + (m21 * wy[k] + m22 * wz[k]);
          double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
          int64_t axis = 0;
          bool miss = false;
          const auto slab = [&](double d, double lo_n, double hi_n, bool out, int64_t a_k) {
            const bool small = std::abs(d) < 1e-15;
            miss = miss | (small & out);
            const double a = lo_n / d, b = hi_n / d;
            const bool swap = a > b;
            const double lo = swap ? b : a, hi = swap ? a : b;
            const bool enter = !small & (lo > t0);
            t0 = enter ? lo : t0;
            axis = enter ? a_k : axis;
            t1 = (!small & (hi < t1)) ? hi : t1;
          };
          slab(dx, lx, ux, out_x, 0);
          slab(dy, ly, uy, out_y, 1);
          slab(dz, lz, uz, out_z, 2);
          const bool take = (live[k] != 0) & !miss & !((t0 > t1) | (t0 <= 1e-6) | (t0 >= best[k]));
          best[k] = take ? t0 : best[k];
          object[k] = take ? id : object[k];
          entered[k] = take ? axis : entered[k];
        }
        break;
      }
      case ShapeKind::kSphere: {
        const double r = ob.size.x();
        const double c = Dot(o, o) - r * r;
        for (size_t k = k0; k < k1; ++k) {
          const double dx = (m00 * wx[k] + m01 * wy[k]) + m02 * wz[k];
          const double dy = (m10 * wx[k] + m11 * wy[k]) + m12 * wz[k];
          const double dz = m20 * wx[k] + (m21 * wy[k] + m22 * wz[k]);
          const double b = (ox * dx + oy * dy) + oz * dz;
          const double disc = b * b - c;
          const double t = -b - std::sqrt(std::max(disc, 0.0));
          const bool take = (live[k] != 0) & !(disc < 0) & !((t <= 1e-6) | (t >= best[k]));
          best[k] = take ? t : best[k];
          object[k] = take ? id : object[k];
        }
        break;
      }
    }
  }
}

using CastRowFn = void (*)(const Scene&, const PosedScene&, size_t, RowCast*);

// The rays as floats or doubles (a float widens to double exactly, so the values are the same).
inline __attribute__((always_inline)) void CastRowRays(const Scene& scene, const PosedScene& ps,
                                                       size_t n, RowCast* row) {
  if (row->fx)
    CastRowBody(scene, ps, n, row->fx, row->fy, row->fz, row);
  else
    CastRowBody(scene, ps, n, row->rx.data(), row->ry.data(), row->rz.data(), row);
}

void CastRowBaseline(const Scene& scene, const PosedScene& ps, size_t n, RowCast* row) {
  CastRowRays(scene, ps, n, row);
}

#if SACCADE_X86_DISPATCH
// AVX2 without FMA: a fused multiply-add would round differently from Cast.
__attribute__((target("avx2"))) void CastRowAvx2(const Scene& scene, const PosedScene& ps, size_t n, RowCast* row) {
  CastRowRays(scene, ps, n, row);
}
// Eight doubles a step. The file is compiled with -ffp-contract=off: AVX-512 has fused
// multiply-adds, and a * b + c must round twice, as in the other builds.
SACCADE_AVX512_TARGET void CastRowAvx512(const Scene& scene, const PosedScene& ps, size_t n,
                                         RowCast* row) {
  CastRowRays(scene, ps, n, row);
}
#endif

}  // namespace

PlaneNormals::PlaneNormals(const Posed& p)
    : down(Rotate(p.world_from_body_r, Eigen::Vector3d(0, 0, -1))),
      up(Rotate(p.world_from_body_r, Eigen::Vector3d(0, 0, 1))) {}

void RowCast::set_rays(const float* x, const float* y, const float* z, size_t n) {
  resize(n);
  fx = x, fy = y, fz = z;
}

void RowCast::set_rays_at(size_t offset, const float* x, const float* y, const float* z, size_t n) {
  if (gx.size() != t.size())
    for (auto* a : {&gx, &gy, &gz}) a->resize(t.size());
  CopySmall(x, n, gx.data() + offset);
  CopySmall(y, n, gy.data() + offset);
  CopySmall(z, n, gz.data() + offset);
  fx = gx.data(), fy = gy.data(), fz = gz.data();
}

void CastRow(const Scene& scene, const PosedScene& ps, RowCast* row) {
  static const CastRowFn body =
      SACCADE_AVX512_OR(CastRowAvx512, SACCADE_AVX2_OR(CastRowAvx2, CastRowBaseline));
  body(scene, ps, row->size(), row);
}

namespace {

void PlaneRunBaseline(const PosedScene& ps, int object, const RowCast& row, size_t k0, size_t k1, double pixel_angle,
                      double* u, double* v, double* footprint, uint8_t* down) {
  const Posed& p = ps.posed[object];
  const PlaneNormals sides(p);
  const Eigen::Vector3d& o = p.camera_in_body;
  for (size_t k = k0; k < k1; ++k) {
    const Eigen::Vector3d w(row.wx[k], row.wy[k], row.wz[k]);
    const Eigen::Vector3d d = Rotate(p.body_from_world_r, w);
    const double t = row.t[k];
    u[k] = o.x() + t * d.x(), v[k] = o.y() + t * d.y();
    down[k] = d.z() > 0;
    const double cos_view = std::max(0.05, std::abs(Dot(down[k] ? sides.down : sides.up, w)));
    footprint[k] = t * pixel_angle / cos_view;
  }
}

#if SACCADE_X86_DISPATCH
__attribute__((target("avx2"))) void PlaneRunAvx2(const PosedScene& ps, int object, const RowCast& row, size_t k0,
                                                  size_t k1, double pixel_angle, double* u, double* v,
                                                  double* footprint, uint8_t* down) {
  const Posed& p = ps.posed[object];
  const PlaneNormals sides(p);
  const Eigen::Matrix3d& m = p.body_from_world_r;
  const __m256d m00 = _mm256_set1_pd(m(0, 0)), m01 = _mm256_set1_pd(m(0, 1)), m02 = _mm256_set1_pd(m(0, 2));
  const __m256d m10 = _mm256_set1_pd(m(1, 0)), m11 = _mm256_set1_pd(m(1, 1)), m12 = _mm256_set1_pd(m(1, 2));
  const __m256d m20 = _mm256_set1_pd(m(2, 0)), m21 = _mm256_set1_pd(m(2, 1)), m22 = _mm256_set1_pd(m(2, 2));
  const __m256d ox = _mm256_set1_pd(p.camera_in_body.x()), oy = _mm256_set1_pd(p.camera_in_body.y());
  const __m256d angle = _mm256_set1_pd(pixel_angle), floor_cos = _mm256_set1_pd(0.05), zero = _mm256_setzero_pd();
  const __m256d sign = _mm256_set1_pd(-0.0);
  size_t k = k0;
  for (; k + 4 <= k1; k += 4) {
    const __m256d wx = _mm256_loadu_pd(&row.wx[k]), wy = _mm256_loadu_pd(&row.wy[k]), wz = _mm256_loadu_pd(&row.wz[k]);
    // Rotate's order: rows 0 and 1 left to right, row 2 right to left; no FMA.
    const __m256d dx = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m00, wx), _mm256_mul_pd(m01, wy)), _mm256_mul_pd(m02, wz));
    const __m256d dy = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m10, wx), _mm256_mul_pd(m11, wy)), _mm256_mul_pd(m12, wz));
    const __m256d dz = _mm256_add_pd(_mm256_mul_pd(m20, wx), _mm256_add_pd(_mm256_mul_pd(m21, wy), _mm256_mul_pd(m22, wz)));
    const __m256d t = _mm256_loadu_pd(&row.t[k]);
    _mm256_storeu_pd(u + k, _mm256_add_pd(ox, _mm256_mul_pd(t, dx)));
    _mm256_storeu_pd(v + k, _mm256_add_pd(oy, _mm256_mul_pd(t, dy)));
    const __m256d is_down = _mm256_cmp_pd(dz, zero, _CMP_GT_OQ);
    // The normal of the side seen: down ? sides.down : sides.up, per lane.
    const __m256d nx = _mm256_blendv_pd(_mm256_set1_pd(sides.up.x()), _mm256_set1_pd(sides.down.x()), is_down);
    const __m256d ny = _mm256_blendv_pd(_mm256_set1_pd(sides.up.y()), _mm256_set1_pd(sides.down.y()), is_down);
    const __m256d nz = _mm256_blendv_pd(_mm256_set1_pd(sides.up.z()), _mm256_set1_pd(sides.down.z()), is_down);
    const __m256d dot = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(nx, wx), _mm256_mul_pd(ny, wy)), _mm256_mul_pd(nz, wz));
    const __m256d a = _mm256_andnot_pd(sign, dot);
    const __m256d cos_view = _mm256_blendv_pd(floor_cos, a, _mm256_cmp_pd(floor_cos, a, _CMP_LT_OQ));  // std::max(0.05, a)
    _mm256_storeu_pd(footprint + k, _mm256_div_pd(_mm256_mul_pd(t, angle), cos_view));
    const int mask = _mm256_movemask_pd(is_down);
    for (int j = 0; j < 4; ++j) down[k + j] = (mask >> j) & 1;
  }
  PlaneRunBaseline(ps, object, row, k, k1, pixel_angle, u, v, footprint, down);
}

// PlaneRunAvx2 eight rays at a time, masks for its selects; the last rays go to it.
SACCADE_AVX512_TARGET void PlaneRunAvx512(const PosedScene& ps, int object, const RowCast& row,
                                          size_t k0, size_t k1, double pixel_angle, double* u,
                                          double* v, double* footprint, uint8_t* down) {
  const Posed& p = ps.posed[object];
  const PlaneNormals sides(p);
  const Eigen::Matrix3d& m = p.body_from_world_r;
  const __m512d m00 = _mm512_set1_pd(m(0, 0)), m01 = _mm512_set1_pd(m(0, 1)),
                m02 = _mm512_set1_pd(m(0, 2));
  const __m512d m10 = _mm512_set1_pd(m(1, 0)), m11 = _mm512_set1_pd(m(1, 1)),
                m12 = _mm512_set1_pd(m(1, 2));
  const __m512d m20 = _mm512_set1_pd(m(2, 0)), m21 = _mm512_set1_pd(m(2, 1)),
                m22 = _mm512_set1_pd(m(2, 2));
  const __m512d ox = _mm512_set1_pd(p.camera_in_body.x()),
                oy = _mm512_set1_pd(p.camera_in_body.y());
  const __m512d angle = _mm512_set1_pd(pixel_angle), floor_cos = _mm512_set1_pd(0.05),
                zero = _mm512_setzero_pd();
  size_t k = k0;
  for (; k + 8 <= k1; k += 8) {
    const __m512d wx = _mm512_loadu_pd(&row.wx[k]), wy = _mm512_loadu_pd(&row.wy[k]),
                  wz = _mm512_loadu_pd(&row.wz[k]);
    // Rotate's order: rows 0 and 1 left to right, row 2 right to left; no FMA.
    const __m512d dx = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(m00, wx), _mm512_mul_pd(m01, wy)),
                                     _mm512_mul_pd(m02, wz));
    const __m512d dy = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(m10, wx), _mm512_mul_pd(m11, wy)),
                                     _mm512_mul_pd(m12, wz));
    const __m512d dz = _mm512_add_pd(_mm512_mul_pd(m20, wx),
                                     _mm512_add_pd(_mm512_mul_pd(m21, wy), _mm512_mul_pd(m22, wz)));
    const __m512d t = _mm512_loadu_pd(&row.t[k]);
    _mm512_storeu_pd(u + k, _mm512_add_pd(ox, _mm512_mul_pd(t, dx)));
    _mm512_storeu_pd(v + k, _mm512_add_pd(oy, _mm512_mul_pd(t, dy)));
    const __mmask8 is_down = _mm512_cmp_pd_mask(dz, zero, _CMP_GT_OQ);
    const __m512d nx =
        _mm512_mask_blend_pd(is_down, _mm512_set1_pd(sides.up.x()), _mm512_set1_pd(sides.down.x()));
    const __m512d ny =
        _mm512_mask_blend_pd(is_down, _mm512_set1_pd(sides.up.y()), _mm512_set1_pd(sides.down.y()));
    const __m512d nz =
        _mm512_mask_blend_pd(is_down, _mm512_set1_pd(sides.up.z()), _mm512_set1_pd(sides.down.z()));
    const __m512d dot = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(nx, wx), _mm512_mul_pd(ny, wy)),
                                      _mm512_mul_pd(nz, wz));
    const __m512d a = _mm512_abs_pd(dot);
    const __m512d cos_view = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(floor_cos, a, _CMP_LT_OQ),
                                                  floor_cos, a);  // std::max(0.05, a)
    _mm512_storeu_pd(footprint + k, _mm512_div_pd(_mm512_mul_pd(t, angle), cos_view));
    for (int j = 0; j < 8; ++j) down[k + j] = (is_down >> j) & 1;
  }
  PlaneRunAvx2(ps, object, row, k, k1, pixel_angle, u, v, footprint, down);
}
#endif

using PlaneRunFn = void (*)(const PosedScene&, int, const RowCast&, size_t, size_t, double, double*, double*, double*,
                            uint8_t*);

}  // namespace

void PlaneRun(const PosedScene& ps, int object, const RowCast& row, size_t k0, size_t k1, double pixel_angle,
              double* u, double* v, double* footprint, uint8_t* down) {
  static const PlaneRunFn run =
      SACCADE_AVX512_OR(PlaneRunAvx512, SACCADE_AVX2_OR(PlaneRunAvx2, PlaneRunBaseline));
  run(ps, object, row, k0, k1, pixel_angle, u, v, footprint, down);
}

void BoxNormals(const Posed& posed, Eigen::Vector3d normals[6]) {
  for (int f = 0; f < 6; ++f) normals[f] = Rotate(posed.world_from_body_r, BoxFaceNormal(f));
}

void BoxRun(const PosedScene& ps, int object, const Eigen::Vector3d& half, const Eigen::Vector3d normals[6],
            const RowCast& row, size_t k0, size_t k1, double pixel_angle, double* u, double* v, double* footprint,
            uint8_t* face) {
  const Posed& p = ps.posed[object];
  const Eigen::Vector3d& o = p.camera_in_body;
  for (size_t k = k0; k < k1; ++k) {
    // BoxHit's arithmetic, as RowCast::hit calls it.
    const Eigen::Vector3d w(row.wx[k], row.wy[k], row.wz[k]);
    const double t = row.t[k];
    face[k] = static_cast<uint8_t>(
        BoxFace(o, Rotate(p.body_from_world_r, w), half, t, static_cast<int>(row.axis[k]), &u[k], &v[k]));
    const double cos_view = std::max(0.05, std::abs(Dot(normals[face[k]], w)));
    footprint[k] = t * pixel_angle / cos_view;
  }
}

}  // namespace saccade::sim
