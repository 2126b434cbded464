// Paper 001's Eqs. 3-6 pinned on hand-computed cases, and the three transfers on a
// synthetic rig whose answers are known exactly.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include "calibration/paper001_transfer.h"

namespace saccade::calib {
namespace {

TEST(Paper001Transfer, Eq6IsKrgbTimesMTimesKeventInverseWithoutDividingByTheScale) {
  Eigen::Matrix3d Ke, Kr, M;
  Ke << 100, 0, 50, 0, 100, 40, 0, 0, 1;
  Kr << 200, 0, 100, 0, 200, 80, 0, 0, 1;
  M << 1, 0, 0.1, 0, 1, 0, 0, 0, 1;
  // K_ev^-1 (60, 40, 1) = (0.1, 0, 1); M -> (0.2, 0, 1); K_rgb -> (140, 80, 1).
  cv::Point2d p = Paper001Transfer(Kr, M, Ke, {60, 40});
  EXPECT_DOUBLE_EQ(p.x, 140);
  EXPECT_DOUBLE_EQ(p.y, 80);
  // A scale of 1.1: the paper takes s1 / s2 = 1, so (0.1, 0, 1.1) -> (130, 88); divided it would be (118.18, 80).
  M << 1, 0, 0, 0, 1, 0, 0, 0, 1.1;
  p = Paper001Transfer(Kr, M, Ke, {60, 40});
  EXPECT_DOUBLE_EQ(p.x, 130);
  EXPECT_DOUBLE_EQ(p.y, 88);
  p = Paper001Transfer(Kr, M, Ke, {60, 40}, true);
  EXPECT_NEAR(p.x, 130 / 1.1, 1e-12);
  EXPECT_NEAR(p.y, 80, 1e-12);
}

TEST(Paper001Transfer, Eqs4And5DivideTheExtrinsicsPerViewAndAverageElementWise) {
  // View 1: E_ev = I, E_rgb = [1 0 .2; 0 1 0; 0 0 1] -> M_1 = E_rgb.
  // View 2: E_ev = 2 I, E_rgb = [2 0 0; 0 2 .2; 0 0 2] -> M_2 = [1 0 0; 0 1 .1; 0 0 1].
  Eigen::Matrix3d ev1 = Eigen::Matrix3d::Identity(), ev2 = 2 * Eigen::Matrix3d::Identity(), rgb1, rgb2;
  rgb1 << 1, 0, 0.2, 0, 1, 0, 0, 0, 1;
  rgb2 << 2, 0, 0, 0, 2, 0.2, 0, 0, 2;
  auto m = Paper001AverageMatrix({ev1, ev2}, {rgb1, rgb2});
  ASSERT_TRUE(m.ok());
  Eigen::Matrix3d want;
  want << 1, 0, 0.1, 0, 1, 0.05, 0, 0, 1;
  EXPECT_TRUE(m->mean.isApprox(want, 1e-12)) << m->mean;
  // Sample standard deviations of {0.2, 0} and {0, 0.1}.
  EXPECT_NEAR(m->std(0, 2), std::sqrt(0.02), 1e-12);
  EXPECT_NEAR(m->std(1, 2), std::sqrt(0.005), 1e-12);
  EXPECT_NEAR(m->std(0, 0), 0, 1e-12);
  EXPECT_EQ(m->views, 2);
  EXPECT_FALSE(Paper001AverageMatrix({ev1}, {}).ok());
}

TEST(Paper001Transfer, PlanarExtrinsicsAreTheRotationsFirstTwoColumnsAndT) {
  const cv::Vec3d rv(0.1, -0.2, 0.3), tv(1, 2, 3);
  cv::Mat R;
  cv::Rodrigues(rv, R);
  const Eigen::Matrix3d e = PlanarExtrinsics(rv, tv);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(e(i, 0), R.at<double>(i, 0));
    EXPECT_DOUBLE_EQ(e(i, 1), R.at<double>(i, 1));
    EXPECT_DOUBLE_EQ(e(i, 2), tv[i]);
  }
}

// Corners of boards at known poses, projected exactly into both cameras of a rig
// without distortion: the plane transfer is exact; with every board at the same
// depth and facing the rig, paper 001's average matrix is that plane's
// homography and exact too; the infinite homography errs by the parallax f b / Z.
TEST(Paper001Transfer, ThreeTransfersOnAnExactRig) {
  Rig rig;
  rig.event_camera = CameraModel(640, 480, 500, 500, 320, 240, DistortionModel::kRadTan, {0, 0, 0, 0, 0});
  rig.rgb_camera = CameraModel(1280, 960, 1000, 1000, 640, 480, DistortionModel::kRadTan, {0, 0, 0, 0, 0});
  rig.rgb_from_event.translation = Eigen::Vector3d(-0.05, 0, 0);
  std::vector<cv::Point3f> obj;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) obj.emplace_back(0.03f * c, 0.03f * r, 0.f);
  std::vector<std::vector<cv::Point2f>> ev, rgb;
  for (double x : {-0.15, -0.05, 0.05}) {
    const cv::Vec3d rv(0, 0, 0), tv(x, -0.06, 1.0);  // fronto-parallel at 1 m
    const cv::Vec3d tv_rgb(x - 0.05, -0.06, 1.0);
    std::vector<cv::Point2f> a, b;
    cv::projectPoints(obj, rv, tv, rig.event_camera.cv_K(), rig.event_camera.cv_dist(), a);
    cv::projectPoints(obj, rv, tv_rgb, rig.rgb_camera.cv_K(), rig.rgb_camera.cv_dist(), b);
    ev.push_back(a);
    rgb.push_back(b);
  }
  auto f = EvaluateTransfers(rig, ev, rgb, obj);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->corners, 3u * 35u);
  EXPECT_LT(f->plane.rms_px, 1e-3);
  EXPECT_LT(f->paper001.rms_px, 1e-3);
  // Parallax at 1 m: f_rgb * b / Z = 1000 * 0.05 / 1 = 50 px.
  EXPECT_NEAR(f->infinite_homography.mean_px, 50.0, 1e-3);
  EXPECT_NEAR(f->infinite_homography.rms_px, 50.0, 1e-3);
  EXPECT_NEAR(f->matrix.mean(0, 2), -0.05, 1e-6);  // t_x / Z in the column-vector layout
}

}  // namespace
}  // namespace saccade::calib
