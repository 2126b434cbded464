// Warp models: each carries an event at (p, t_k) to the reference time t_ref of
// its window, W(p, dt; theta) with dt = t_ref - t_k (seconds) and p in normalised
// image coordinates. theta = 0 is the identity for every model.
//
//   translation   (v_x, v_y)                      W = p + v dt
//   rotation      (omega) about the principal point  W = R(omega dt) p
//   affine        (m11, m12, m21, m22, b_x, b_y)  W = p + (M p + b) dt
//   similarity    (v_x, v_y, omega, s)            W = p + (v + omega (-y, x) + s p) dt
//   tv-affine     (a_x, a_y, a_z)                 W = p + (a_z p - (a_x, a_y)) dt
//                 paper 000's time-variant affine model, exact for a fronto-parallel
//                 plane at constant velocity; a = nu / Z(t_ref), TTC = 1 / a_z
//   scaling       (s) about a fixed centre c       W = c + (p - c)(1 + s dt)
//
// Flows are in normalised units per second, so their values do not depend on the focal length.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <type_traits>

namespace saccade::motion {

enum class WarpKind { kTranslation, kRotation, kAffine, kSimilarity, kTimeVariantAffine, kScaling };
constexpr int kMaxWarpParams = 6;

int NumParams(WarpKind kind);
const char* WarpName(WarpKind kind);  // translation, rotation, affine, similarity, tv-affine, scaling
std::optional<WarpKind> ParseWarp(const std::string& name);

struct WarpModel {
  WarpKind kind = WarpKind::kTimeVariantAffine;
  double cx = 0, cy = 0;  // centre of the scaling model, normalised

  int num_params() const { return NumParams(kind); }
  // The relative rate of expansion nu_z / Z implied by theta (a_z; half the affine
  // trace; s); 0 for the models without one. TTC = 1 / divergence.
  double divergence(const double* theta) const;
  // W and, when jx / jy are given, its derivatives dW_x/dtheta, dW_y/dtheta.
  void apply(const double* theta, double x, double y, double dt, double* wx, double* wy, double* jx = nullptr,
             double* jy = nullptr) const;
};

// The per-model warp, for loops that dispatch once (VisitWarp) instead of per event.
template <WarpKind K>
inline void WarpT(const WarpModel& m, const double* th, double x, double y, double dt, double* wx, double* wy,
                  double* jx, double* jy) {
  if constexpr (K == WarpKind::kTranslation) {
    *wx = x + th[0] * dt;
    *wy = y + th[1] * dt;
    if (jx) { jx[0] = dt; jx[1] = 0; jy[0] = 0; jy[1] = dt; }
  } else if constexpr (K == WarpKind::kRotation) {
    const double c = std::cos(th[0] * dt), s = std::sin(th[0] * dt);
    *wx = c * x - s * y;
    *wy = s * x + c * y;
    if (jx) { jx[0] = -dt * *wy; jy[0] = dt * *wx; }
  } else if constexpr (K == WarpKind::kAffine) {
    *wx = x + (th[0] * x + th[1] * y + th[4]) * dt;
    *wy = y + (th[2] * x + th[3] * y + th[5]) * dt;
    if (jx) {
      jx[0] = x * dt; jx[1] = y * dt; jx[2] = 0; jx[3] = 0; jx[4] = dt; jx[5] = 0;
      jy[0] = 0; jy[1] = 0; jy[2] = x * dt; jy[3] = y * dt; jy[4] = 0; jy[5] = dt;
    }
  } else if constexpr (K == WarpKind::kSimilarity) {
    *wx = x + (th[0] - th[2] * y + th[3] * x) * dt;
    *wy = y + (th[1] + th[2] * x + th[3] * y) * dt;
    if (jx) {
      jx[0] = dt; jx[1] = 0; jx[2] = -y * dt; jx[3] = x * dt;
      jy[0] = 0; jy[1] = dt; jy[2] = x * dt; jy[3] = y * dt;
    }
  } else if constexpr (K == WarpKind::kTimeVariantAffine) {
    *wx = x + (th[2] * x - th[0]) * dt;
    *wy = y + (th[2] * y - th[1]) * dt;
    if (jx) { jx[0] = -dt; jx[1] = 0; jx[2] = x * dt; jy[0] = 0; jy[1] = -dt; jy[2] = y * dt; }
  } else {
    *wx = m.cx + (x - m.cx) * (1 + th[0] * dt);
    *wy = m.cy + (y - m.cy) * (1 + th[0] * dt);
    if (jx) { jx[0] = (x - m.cx) * dt; jy[0] = (y - m.cy) * dt; }
  }
}

// Calls fn(std::integral_constant<WarpKind, K>{}) for the model's kind.
template <typename Fn>
decltype(auto) VisitWarp(WarpKind kind, Fn&& fn) {
  using K = WarpKind;
  switch (kind) {
    case K::kTranslation: return fn(std::integral_constant<K, K::kTranslation>{});
    case K::kRotation: return fn(std::integral_constant<K, K::kRotation>{});
    case K::kAffine: return fn(std::integral_constant<K, K::kAffine>{});
    case K::kSimilarity: return fn(std::integral_constant<K, K::kSimilarity>{});
    case K::kTimeVariantAffine: return fn(std::integral_constant<K, K::kTimeVariantAffine>{});
    case K::kScaling: break;
  }
  return fn(std::integral_constant<K, K::kScaling>{});
}

}  // namespace saccade::motion
