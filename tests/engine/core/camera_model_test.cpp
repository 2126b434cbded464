#include "engine/core/camera_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "tests/support/eigen_matchers.h"

namespace saccade {
namespace {

using test::EigenNear;

CameraModel RadTanCam() {
  return CameraModel(1280, 720, 1050.5, 1049.2, 641.3, 358.7, DistortionModel::kRadTan,
                     {-0.28, 0.09, 0.0012, -0.0008, -0.012});
}
CameraModel EquidistantCam() {
  return CameraModel(640, 480, 330.0, 331.5, 319.2, 241.1, DistortionModel::kEquidistant,
                     {-0.012, 0.004, -0.0015, 0.0002});
}

class RoundTripTest : public ::testing::TestWithParam<int> {};

TEST_P(RoundTripTest, ProjectOfUnprojectIsTheSamePixel) {
  const CameraModel cam = GetParam() == 0 ? RadTanCam() : GetParam() == 1 ? EquidistantCam()
                                                                          : CameraModel::Ideal(346, 260, 250);
  double worst = 0;
  for (int v = 0; v < cam.height(); v += 7) {
    for (int u = 0; u < cam.width(); u += 7) {
      const Eigen::Vector2d px(u + 0.25, v + 0.75);
      const Eigen::Vector3d ray = cam.unproject(px);
      EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
      const auto back = cam.project(ray * 3.7);  // any depth along the ray
      ASSERT_TRUE(back.has_value());
      worst = std::max(worst, (*back - px).norm());
    }
  }
  EXPECT_LT(worst, 1e-9) << "worst round-trip error " << worst << " px";
}

INSTANTIATE_TEST_SUITE_P(Models, RoundTripTest, ::testing::Values(0, 1, 2));

TEST(CameraModelTest, RadTanMatchesOpenCvProjectPoints) {
  const CameraModel cam = RadTanCam();
  std::vector<cv::Point3d> pts;
  for (double x = -0.5; x <= 0.5; x += 0.1)
    for (double y = -0.3; y <= 0.3; y += 0.1) pts.emplace_back(x * 2, y * 2, 2.0);
  std::vector<cv::Point2d> ref;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cam.cv_K(), cam.cv_dist(), ref);
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto p = cam.project(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z));
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->x(), ref[i].x, 1e-9);
    EXPECT_NEAR(p->y(), ref[i].y, 1e-9);
  }
}

TEST(CameraModelTest, EquidistantMatchesOpenCvFisheye) {
  const CameraModel cam = EquidistantCam();
  std::vector<cv::Point3d> pts;
  for (double x = -1.5; x <= 1.5; x += 0.25)
    for (double y = -1.0; y <= 1.0; y += 0.25) pts.emplace_back(x, y, 1.0);
  std::vector<cv::Point2d> ref;
  cv::fisheye::projectPoints(pts, ref, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cam.cv_K(), cam.cv_dist());
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto p = cam.project(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z));
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->x(), ref[i].x, 1e-9);
    EXPECT_NEAR(p->y(), ref[i].y, 1e-9);
  }
}

TEST(CameraModelTest, EquidistantImagesRaysBeyondNinetyDegrees) {
  const CameraModel cam = EquidistantCam();
  const Eigen::Vector3d behind(1.0, 0.2, -0.3);
  const auto px = cam.project(behind);
  ASSERT_TRUE(px.has_value());
  EXPECT_THAT(cam.unproject(*px), EigenNear(behind.normalized(), 1e-9));
  EXPECT_FALSE(RadTanCam().project(behind).has_value());
}

TEST(CameraModelTest, UndistortInvertsDistortBothModels) {
  for (const CameraModel& cam : {RadTanCam(), EquidistantCam()}) {
    for (double x = -0.6; x <= 0.6; x += 0.15) {
      for (double y = -0.4; y <= 0.4; y += 0.1) {
        const Eigen::Vector2d p(x, y);
        EXPECT_THAT(cam.undistort(cam.distort(p)), EigenNear(p, 1e-12)) << DistortionModelName(cam.distortion_model());
      }
    }
  }
}

TEST(CameraModelTest, UndistortPixelAgreesWithOpenCv) {
  const CameraModel cam = RadTanCam();
  std::vector<cv::Point2d> in{{10, 12}, {640, 360}, {1200, 700}, {300, 500}};
  std::vector<cv::Point2d> out;
  cv::undistortPoints(in, out, cam.cv_K(), cam.cv_dist(), cv::noArray(), cam.cv_K(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d u = cam.undistort_pixel({in[i].x, in[i].y});
    EXPECT_NEAR(u.x(), out[i].x, 1e-6);
    EXPECT_NEAR(u.y(), out[i].y, 1e-6);
  }
}

TEST(CameraModelTest, UndistortionMapsPointAtTheDistortedPixel) {
  for (const CameraModel& cam : {RadTanCam(), EquidistantCam()}) {
    cv::Mat mx, my;
    cam.undistortion_maps(&mx, &my);
    ASSERT_EQ(mx.type(), CV_32FC1);
    ASSERT_EQ(mx.cols, cam.width());
    ASSERT_EQ(mx.rows, cam.height());
    for (int v = 20; v < cam.height(); v += 97) {
      for (int u = 20; u < cam.width(); u += 101) {
        // The ideal pixel (u, v) samples the distorted image where its ray lands.
        const Eigen::Vector3d ray((u - cam.cx()) / cam.fx(), (v - cam.cy()) / cam.fy(), 1.0);
        const auto d = cam.project(ray);
        ASSERT_TRUE(d);
        EXPECT_NEAR(mx.at<float>(v, u), d->x(), 2e-3);
        EXPECT_NEAR(my.at<float>(v, u), d->y(), 2e-3);
      }
    }
  }
}

TEST(CameraModelTest, JsonRoundTripIsExact) {
  for (const CameraModel& cam : {RadTanCam(), EquidistantCam(), CameraModel::Ideal(640, 480, 500)}) {
    nlohmann::json j = cam;
    auto back = CameraModelFromJson(nlohmann::json::parse(j.dump()));
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(*back, cam);
  }
}

TEST(CameraModelTest, CheckAndJsonRejectBadCameras) {
  EXPECT_FALSE(CameraModel(0, 480, 500, 500, 320, 240).Check().ok());
  EXPECT_FALSE(CameraModel(640, 480, -5, 500, 320, 240).Check().ok());
  EXPECT_FALSE(CameraModel(640, 480, 500, 500, 320, 240, DistortionModel::kEquidistant, {0.1}).Check().ok());
  EXPECT_TRUE(CameraModel(640, 480, 500, 500, 320, 240, DistortionModel::kRadTan, {0.1, 0, 0, 0}).Check().ok());
  auto r = CameraModelFromJson(nlohmann::json::parse(R"({"width":640,"height":480,"intrinsics":[1,2,3]})"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("intrinsics"), std::string::npos);
  auto m = CameraModelFromJson(nlohmann::json::parse(
      R"({"width":640,"height":480,"intrinsics":[1,2,3,4],"distortion_model":"banana"})"));
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("banana"), std::string::npos);
}

TEST(RigidTransformTest, ComposeAndInvert) {
  RigidTransform b_from_a;
  b_from_a.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  b_from_a.translation = {0.075, -0.01, 0.002};
  const Eigen::Vector3d x_a(1, 2, 3);
  const Eigen::Vector3d x_b = b_from_a.apply(x_a);
  EXPECT_THAT(b_from_a.inverse().apply(x_b), EigenNear(x_a, 1e-12));
  const RigidTransform id = b_from_a.inverse() * b_from_a;
  EXPECT_THAT(id.matrix(), EigenNear(Eigen::Matrix4d::Identity(), 1e-12));
}

}  // namespace
}  // namespace saccade
