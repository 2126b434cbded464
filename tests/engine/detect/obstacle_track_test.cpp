// Obstacle position, velocity and repulsive command (paper 002 Section 4).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/detect/obstacle_track.h"

namespace saccade::detect {
namespace {

TEST(ObstacleTrackTest, KalmanRecoversAConstantVelocity) {
  ConstantVelocityKalman kf(1.0, 1e-4);
  const Eigen::Vector3d p0(1, -0.5, 4), v(6, -1, 0.5);
  kf.Init(0, p0);
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.01 * k;
    const double wobble = (k % 2 ? 1 : -1) * 0.005;  // +-5 mm measurement error
    kf.Update(static_cast<int64_t>(std::llround(t * 1e6)), p0 + v * t + Eigen::Vector3d::Constant(wobble));
  }
  EXPECT_LT((kf.velocity() - v).norm(), 0.3);
  EXPECT_LT((kf.position() - (p0 + v * 0.4)).norm(), 0.01);
  EXPECT_LT(kf.covariance()(3, 3), 1.0);  // the velocity became known
}

TEST(ObstacleTrackTest, RepulsiveForceIsConcaveAndPerpendicular) {
  RepulsiveField f;
  f.k_r = 2, f.gamma = 2, f.eta0 = 4;
  const Eigen::Vector3d drone(0, 0, 0), v(-5, 0, 0);
  // An obstacle 2 m ahead-left crossing in x: theta is the part of (drone - obstacle) across its path.
  const Eigen::Vector3d obs(1, 0, 1.7320508075688772);  // eta = 2
  const Eigen::Vector3d F = RepulsiveForce(f, drone, obs, v);
  EXPECT_NEAR(F.norm(), 2 * (1 - 0.25), 1e-9);
  EXPECT_NEAR(F.dot(v), 0, 1e-9);
  EXPECT_LT(F.z(), 0);  // pushed away from the obstacle's side
  EXPECT_EQ(RepulsiveForce(f, drone, Eigen::Vector3d(0, 0, 5), v), Eigen::Vector3d::Zero());  // beyond eta0
  // Heading straight at the drone: a sideways push of the same size.
  const Eigen::Vector3d head_on = RepulsiveForce(f, drone, Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, 0, -5));
  EXPECT_NEAR(head_on.norm(), 1.5, 1e-9);
  EXPECT_NEAR(head_on.z(), 0, 1e-9);
}

TEST(ObstacleTrackTest, DepthOfTheNearestPartAndTheTrackAcrossWindows) {
  cv::Mat depth(100, 100, CV_32F, cv::Scalar(9.0f));  // a wall 9 m away
  depth(cv::Rect(40, 40, 10, 10)).setTo(2.0f);          // a ball 2 m away
  const cv::Rect2d box(35, 35, 20, 20);                 // 100 ball pixels of 400
  EXPECT_NEAR(*MeanDepthInBox(depth, box, 1.0), (100 * 2.0 + 300 * 9.0) / 400, 1e-6);  // the paper's mean
  EXPECT_NEAR(*MeanDepthInBox(depth, box, 0.25), 2.0, 1e-6);
  EXPECT_FALSE(MeanDepthInBox(cv::Mat::zeros(100, 100, CV_32F), box).has_value());

  const CameraModel cam(100, 100, 50.0, 50.0, 49.5, 49.5);
  EXPECT_NEAR(BackProjectCentre(cam, cv::Rect2d(59.5, 49.5, 20, 0), 2.0).x(), 2.0 * 0.4, 1e-12);
  TrackerParams tp;
  tp.depth_fraction = 0.25;
  ObstacleTracker tracker(cam, nullptr, tp);
  auto a = tracker.Add(0, box, depth);
  auto b = tracker.Add(10000, box, depth);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->track_id, b->track_id);
  EXPECT_NEAR(a->depth_m, 2.0, 1e-6);
  // Much later: a new track.
  auto c = tracker.Add(900000, box, depth);
  ASSERT_TRUE(c);
  EXPECT_NE(c->track_id, b->track_id);
}

}  // namespace
}  // namespace saccade::detect
