#include "engine/motion/warp.h"

namespace saccade::motion {

int NumParams(WarpKind kind) {
  switch (kind) {
    case WarpKind::kTranslation: return 2;
    case WarpKind::kRotation: return 1;
    case WarpKind::kAffine: return 6;
    case WarpKind::kSimilarity: return 4;
    case WarpKind::kTimeVariantAffine: return 3;
    case WarpKind::kScaling: return 1;
  }
  return 0;
}

const char* WarpName(WarpKind kind) {
  switch (kind) {
    case WarpKind::kTranslation: return "translation";
    case WarpKind::kRotation: return "rotation";
    case WarpKind::kAffine: return "affine";
    case WarpKind::kSimilarity: return "similarity";
    case WarpKind::kTimeVariantAffine: return "tv-affine";
    case WarpKind::kScaling: return "scaling";
  }
  return "?";
}

std::optional<WarpKind> ParseWarp(const std::string& name) {
  for (WarpKind k : {WarpKind::kTranslation, WarpKind::kRotation, WarpKind::kAffine, WarpKind::kSimilarity,
                     WarpKind::kTimeVariantAffine, WarpKind::kScaling})
    if (name == WarpName(k)) return k;
  return std::nullopt;
}

double WarpModel::divergence(const double* theta) const {
  switch (kind) {
    case WarpKind::kAffine: return 0.5 * (theta[0] + theta[3]);
    case WarpKind::kSimilarity: return theta[3];
    case WarpKind::kTimeVariantAffine: return theta[2];
    case WarpKind::kScaling: return theta[0];
    default: return 0;
  }
}

void WarpModel::apply(const double* theta, double x, double y, double dt, double* wx, double* wy, double* jx,
                      double* jy) const {
  VisitWarp(kind, [&](auto k) { WarpT<decltype(k)::value>(*this, theta, x, y, dt, wx, wy, jx, jy); });
}

}  // namespace saccade::motion
