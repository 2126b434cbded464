#include "engine/motion/warp.h"

#include <gtest/gtest.h>

#include <utility>

#include "engine/motion/window_events.h"

#include "tests/support/motion_generators.h"

namespace saccade::motion {
namespace {

const WarpKind kAll[] = {WarpKind::kTranslation, WarpKind::kRotation, WarpKind::kAffine,
                         WarpKind::kSimilarity, WarpKind::kTimeVariantAffine, WarpKind::kScaling};

const double kTheta[6] = {0.3, -0.2, 0.5, 0.1, -0.4, 0.25};

// A distorted camera's undistortion table: each pixel's normalised coordinates are
// the camera's unprojection, in the original and in a copy (which shares the table).
TEST(Undistorter, TableMatchesTheCameraAndCopiesAgree) {
  const CameraModel cam(320, 240, 300.5, 299.2, 161.3, 118.7, DistortionModel::kRadTan,
                        {-0.28, 0.09, 0.0012, -0.0008, -0.012});
  const Undistorter und(cam);
  const Undistorter copy = und;
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{319, 239}, std::pair{160, 120}, std::pair{37, 201}}) {
    const Eigen::Vector3d b = cam.unproject(Eigen::Vector2d(x, y));
    EXPECT_NEAR(und.normalised(x, y).x(), b.x() / b.z(), 1e-6) << x << "," << y;
    EXPECT_NEAR(und.normalised(x, y).y(), b.y() / b.z(), 1e-6) << x << "," << y;
    EXPECT_EQ(copy.normalised(x, y), und.normalised(x, y));
  }
}

TEST(Warp, NamesRoundTrip) {
  for (WarpKind k : kAll) EXPECT_EQ(ParseWarp(WarpName(k)), k);
  EXPECT_FALSE(ParseWarp("homography").has_value());
}

TEST(Warp, ZeroIsIdentity) {
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  for (WarpKind k : kAll) {
    WarpModel m{k, 0.1, -0.2};
    double wx, wy;
    m.apply(zero, 0.3, -0.4, 0.07, &wx, &wy);
    EXPECT_DOUBLE_EQ(wx, 0.3) << WarpName(k);
    EXPECT_DOUBLE_EQ(wy, -0.4) << WarpName(k);
  }
}

TEST(Warp, InverseWarpIsExact) {
  for (WarpKind k : kAll) {
    WarpModel m{k, 0.1, -0.2};
    double px, py, wx, wy;
    test::InverseWarp(m, kTheta, 0.2, 0.15, 0.09, &px, &py);
    m.apply(kTheta, px, py, 0.09, &wx, &wy);
    EXPECT_NEAR(wx, 0.2, 1e-14) << WarpName(k);
    EXPECT_NEAR(wy, 0.15, 1e-14) << WarpName(k);
  }
}

TEST(Warp, JacobianMatchesFiniteDifferences) {
  for (WarpKind k : kAll) {
    WarpModel m{k, 0.1, -0.2};
    const int P = m.num_params();
    double wx, wy, jx[6], jy[6];
    m.apply(kTheta, 0.2, 0.15, 0.09, &wx, &wy, jx, jy);
    for (int j = 0; j < P; ++j) {
      double tp[6], tm[6], xp, yp, xm, ym;
      std::copy(kTheta, kTheta + 6, tp);
      std::copy(kTheta, kTheta + 6, tm);
      tp[j] += 1e-6;
      tm[j] -= 1e-6;
      m.apply(tp, 0.2, 0.15, 0.09, &xp, &yp);
      m.apply(tm, 0.2, 0.15, 0.09, &xm, &ym);
      EXPECT_NEAR(jx[j], (xp - xm) / 2e-6, 1e-9) << WarpName(k) << " param " << j;
      EXPECT_NEAR(jy[j], (yp - ym) / 2e-6, 1e-9) << WarpName(k) << " param " << j;
    }
  }
}

TEST(Warp, TimeVariantAffineIsExactForALoomingPlane) {
  // A fronto-parallel plane at Z_ref = 10 m at t_ref, closing at nu = (0.5, -0.2, 5) m/s
  // (the camera moves towards it): a = nu / Z_ref, TTC = Z_ref / nu_z = 2 s.
  const Eigen::Vector3d P_ref(1.2, -0.7, 10.0), nu(0.5, -0.2, 5.0);
  const double a[3] = {nu.x() / 10, nu.y() / 10, nu.z() / 10};
  WarpModel m{WarpKind::kTimeVariantAffine};
  for (double dt : {-0.3, -0.05, 0.1, 0.4}) {  // dt = t_ref - t
    const Eigen::Vector3d P = P_ref + nu * dt;  // at t the camera is dt * nu further back
    double wx, wy;
    m.apply(a, P.x() / P.z(), P.y() / P.z(), dt, &wx, &wy);
    EXPECT_NEAR(wx, P_ref.x() / P_ref.z(), 1e-14);
    EXPECT_NEAR(wy, P_ref.y() / P_ref.z(), 1e-14);
  }
  EXPECT_DOUBLE_EQ(1.0 / m.divergence(a), 2.0);
}

TEST(Warp, DivergenceOfEachModel) {
  EXPECT_DOUBLE_EQ((WarpModel{WarpKind::kAffine}.divergence(kTheta)), 0.5 * (0.3 + 0.1));
  EXPECT_DOUBLE_EQ((WarpModel{WarpKind::kSimilarity}.divergence(kTheta)), 0.1);
  EXPECT_DOUBLE_EQ((WarpModel{WarpKind::kScaling}.divergence(kTheta)), 0.3);
  EXPECT_DOUBLE_EQ((WarpModel{WarpKind::kTranslation}.divergence(kTheta)), 0.0);
}

}  // namespace
}  // namespace saccade::motion
