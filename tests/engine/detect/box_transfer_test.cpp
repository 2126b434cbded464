// Event boxes into the RGB image through the rig, against boxes projected
// directly from 3-D.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "engine/detect/box_transfer.h"

namespace saccade::detect {
namespace {

Rig SideBySide() {
  Rig r;
  r.event_camera = CameraModel(640, 480, 500.0, 500.0, 319.5, 239.5);
  r.rgb_camera = CameraModel(1280, 720, 900.0, 900.0, 639.5, 359.5);
  r.rgb_from_event.translation = Eigen::Vector3d(-0.1, 0, 0);  // the RGB camera 10 cm to the right
  return r;
}

// The bounding box of a 3-D rectangle's outline in a camera.
cv::Rect2d Projected(const CameraModel& cam, const RigidTransform& cam_from_world, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (int k = 0; k <= 64; ++k) {
    const double f = k / 64.0;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(lo.x() + f * (hi.x() - lo.x()), lo.y(), lo.z()),
                                     Eigen::Vector3d(lo.x() + f * (hi.x() - lo.x()), hi.y(), lo.z()),
                                     Eigen::Vector3d(lo.x(), lo.y() + f * (hi.y() - lo.y()), lo.z()),
                                     Eigen::Vector3d(hi.x(), lo.y() + f * (hi.y() - lo.y()), lo.z())}) {
      const auto q = cam.project(cam_from_world.apply(p));
      x0 = std::min(x0, q->x()), y0 = std::min(y0, q->y()), x1 = std::max(x1, q->x()), y1 = std::max(y1, q->y());
    }
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

TEST(BoxTransferTest, PlaneAtTheTrueDepthMatchesDirectProjection) {
  Rig rig = SideBySide();
  rig.rgb_from_event.rotation = Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitY()).toRotationMatrix();
  rig.event_camera = CameraModel(640, 480, 500.0, 500.0, 319.5, 239.5, DistortionModel::kRadTan, {-0.2, 0.05, 0.001, -0.001, 0.0});
  const Eigen::Vector3d lo(-0.6, -0.4, 6.0), hi(0.5, 0.9, 6.0);  // a fronto-parallel board 6 m away
  const cv::Rect2d ev = Projected(rig.event_camera, RigidTransform(), lo, hi);
  const cv::Rect2d truth = Projected(rig.rgb_camera, rig.rgb_from_event, lo, hi);
  BoxTransfer t;
  t.depth_m = 6.0;
  const auto rgb = TransferBox(ev, rig, t);
  ASSERT_TRUE(rgb.has_value());
  EXPECT_NEAR(rgb->x, truth.x, 1.5);
  EXPECT_NEAR(rgb->y, truth.y, 1.5);
  EXPECT_NEAR(rgb->width, truth.width, 3.0);
  EXPECT_NEAR(rgb->height, truth.height, 3.0);
}

TEST(BoxTransferTest, ParallaxShrinksWithDepthAndVanishesAtInfinity) {
  const Rig rig = SideBySide();
  const cv::Rect2d ev(300, 200, 40, 80);
  BoxTransfer inf;
  inf.at_infinity = true;
  const auto a = TransferBox(ev, rig, inf);
  ASSERT_TRUE(a);
  // Same rotation: the box scales by 900 / 500 about the principal points.
  EXPECT_NEAR(a->x, 639.5 + (300 - 319.5) * 1.8, 1e-6);
  EXPECT_NEAR(a->width, 40 * 1.8, 1e-6);
  for (double z : {2.0, 5.0, 20.0}) {
    BoxTransfer t;
    t.depth_m = z;
    const auto b = TransferBox(ev, rig, t);
    ASSERT_TRUE(b);
    EXPECT_NEAR(b->x - a->x, -900 * 0.1 / z, 1e-6) << z;  // disparity f B / Z, leftwards
    EXPECT_NEAR(b->width, a->width, 1e-6);
  }
  // Padding, and clipping to the RGB image.
  BoxTransfer pad;
  pad.at_infinity = true;
  pad.padding_px = 100;
  const auto p = TransferBox(cv::Rect2d(0, 0, 20, 20), rig, pad);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->x, 0);
  EXPECT_EQ(p->y, 0);
  EXPECT_NEAR(p->x + p->width, 639.5 + (20 - 319.5) * 1.8 + 100, 1e-6);
}

}  // namespace
}  // namespace saccade::detect
