// Paper 002's detector stage by stage, on inputs with exact answers.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "engine/detect/ego_motion.h"
#include "engine/detect/obstacle.h"
#include "engine/eval/detection_metrics.h"
#include "tests/support/detection_scenes.h"

namespace saccade::detect {
namespace {

TEST(ObstacleTest, AdaptiveWindowFollowsBothCases) {
  AdaptiveWindow p;
  p.dt_min_us = 5000, p.dt_max_us = 40000, p.n = 100;
  // (ii) nothing detected before: min(N / min(C, N) * dt_min, dt_max).
  EXPECT_EQ(NextWindowUs(p, false, 50, 0), 10000);
  EXPECT_EQ(NextWindowUs(p, false, 500, 0), 5000);  // C >= N: the shortest window
  EXPECT_EQ(NextWindowUs(p, false, 5, 0), 40000);   // capped
  EXPECT_EQ(NextWindowUs(p, false, 0, 0), 40000);
  // (i) detected before: max(N / max(C, N) * dt_prev, dt_min).
  EXPECT_EQ(NextWindowUs(p, true, 200, 20000), 10000);
  EXPECT_EQ(NextWindowUs(p, true, 50, 20000), 20000);  // C < N: keep the window
  EXPECT_EQ(NextWindowUs(p, true, 10000, 20000), 5000);
}

TEST(ObstacleTest, MreqKeepsTheKNewestTimestampsOfTheFourNeighbours) {
  std::vector<WarpedEvent> ev = {{10.0f, 10.0f, 1100}, {10.0f, 10.0f, 1200}, {10.0f, 10.0f, 1300}, {20.5f, 5.5f, 1000}};
  cv::Mat img;
  std::vector<uint8_t> ws;
  MreqImage(ev, 40, 30, 2, 1000, &img, &ws);
  // (10, 10) and its +1 neighbours hold 201 and 301 (t - t0 + 1): mean 251.
  EXPECT_FLOAT_EQ(img.at<float>(10, 10), 251.0f);
  EXPECT_FLOAT_EQ(img.at<float>(11, 11), 251.0f);
  // One event at (20.5, 5.5): its four nearest pixels hold 1 of K = 2 slots.
  EXPECT_FLOAT_EQ(img.at<float>(5, 20), 0.5f);
  EXPECT_FLOAT_EQ(img.at<float>(6, 21), 0.5f);
  EXPECT_FLOAT_EQ(img.at<float>(12, 10), 0.0f);
  // The workspace is clean for the next window.
  MreqImage({{3.0f, 3.0f, 1000}}, 40, 30, 2, 1000, &img, &ws);
  EXPECT_FLOAT_EQ(img.at<float>(10, 10), 0.0f);
  EXPECT_FLOAT_EQ(img.at<float>(3, 3), 0.5f);
  // The time image averages every timestamp.
  cv::Mat ti, counts;
  TimeImage(ev, 40, 30, 1000, &ti, &counts);
  EXPECT_FLOAT_EQ(ti.at<float>(10, 10), 201.0f);
}

TEST(ObstacleTest, WarpUndoesRotationAndTranslation) {
  const CameraModel cam(346, 260, 255.0, 255.0, 172.5, 129.5);
  EgoMotionWarper warper(cam);
  const Eigen::Vector3d omega(0.1, 0.6, -0.2), v(1.0, 0.2, 0.0);
  const double depth = 3.0;
  cv::Mat dm(260, 346, CV_32F, cv::Scalar(static_cast<float>(depth)));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-0.6, 0.6);
  for (bool translate : {false, true}) {
    std::vector<Event> ev;
    std::vector<Eigen::Vector2d> truth;
    for (int k = 0; k < 200; ++k) {
      // A static point at t0, seen at t by a camera turned by exp([omega] t) and moved by v t.
      const Eigen::Vector3d X0(U(rng) * depth, U(rng) * depth * 0.7, depth);
      const double t = 0.0001 * k;
      const Eigen::Matrix3d R = Eigen::AngleAxisd(omega.norm() * t, omega.normalized()).toRotationMatrix();
      const Eigen::Vector3d shift = translate ? Eigen::Vector3d(v * t) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d Xt = R.transpose() * (X0 - shift);
      const double x = cam.fx() * Xt.x() / Xt.z() + cam.cx(), y = cam.fy() * Xt.y() / Xt.z() + cam.cy();
      if (x < 0 || y < 0 || x > 345 || y > 259) continue;
      ev.emplace_back(static_cast<int64_t>(std::llround(t * 1e6)), static_cast<uint16_t>(std::lround(x)),
                      static_cast<uint16_t>(std::lround(y)), 1);
      truth.emplace_back(cam.fx() * X0.x() / X0.z() + cam.cx(), cam.fy() * X0.y() / X0.z() + cam.cy());
    }
    std::vector<WarpedEvent> out;
    // The depth of a pixel is that of its point at t; a fronto-parallel plane
    // moving sideways keeps it: the warp is exact but for the pixel rounding.
    warper.Warp(EventSpan(ev.data(), ev.size()), 0, omega, translate ? v : Eigen::Vector3d::Zero(), dm, translate, &out);
    ASSERT_EQ(out.size(), ev.size());
    double worst = 0;
    for (size_t i = 0; i < out.size(); ++i) worst = std::max(worst, std::hypot(out[i].x - truth[i].x(), out[i].y - truth[i].y()));
    EXPECT_LT(worst, 0.75) << (translate ? "rotation + translation" : "rotation");
  }
}

TEST(ObstacleTest, MomentsRoiSettlesOnTheBlob) {
  cv::Mat img = cv::Mat::zeros(260, 346, CV_32F);
  img(cv::Rect(50, 60, 20, 20)).setTo(255);
  img.at<float>(200, 300) = 30;  // a faint speck far away
  const auto roi = MomentsRoi(img, 8, 36);
  ASSERT_TRUE(roi.has_value());
  EXPECT_NEAR(roi->x + roi->width / 2, 59.5, 0.5);
  EXPECT_NEAR(roi->y + roi->height / 2, 69.5, 0.5);
  EXPECT_NEAR(roi->width, 4 * 20 / std::sqrt(12.0), 0.5);  // four standard deviations of a 20 px square
  EXPECT_FALSE(MomentsRoi(cv::Mat::zeros(260, 346, CV_32F), 8, 36).has_value());
  // The ROI's own contrast: its peak 255 against the speck's 30 elsewhere.
  cv::Mat img8;
  img.convertTo(img8, CV_8U);
  EXPECT_NEAR(RoiContrast(img8, *roi), (255.0 - 30.0) / 255.0, 1e-12);
  img8.at<uint8_t>(250, 10) = 255;  // as bright as the blob: nothing stands out
  EXPECT_EQ(RoiContrast(img8, *roi), 0.0);
  EXPECT_TRUE(std::isnan(RoiContrast(img8, cv::Rect2d(150, 150, 10, 10))));  // nothing inside
  EXPECT_FALSE(MomentsRoi(img, 8, 1e6).has_value());  // below the area threshold
}

TEST(ObstacleTest, RelativeContrastAndScoring) {
  cv::Mat img = cv::Mat::zeros(100, 100, CV_32F);
  img.at<float>(20, 20) = 200;
  img.at<float>(80, 80) = 50;
  EXPECT_DOUBLE_EQ(RoiContrast(img, cv::Rect2d(10, 10, 20, 20)), 0.75);
  EXPECT_TRUE(std::isnan(RoiContrast(img, cv::Rect2d(40, 40, 10, 10))));
  EXPECT_TRUE(eval::DetectsObstacle(cv::Rect2d(15, 15, 20, 20), cv::Rect2d(10, 10, 20, 20)));
  EXPECT_FALSE(eval::DetectsObstacle(cv::Rect2d(50, 50, 20, 20), cv::Rect2d(10, 10, 20, 20)));
}

// A static camera; a 20 px square crossing at 3 px/ms between 30 and 90 ms,
// plus background activity: every method finds it whenever it is in view.
TEST(ObstacleTest, EveryMethodFindsACrossingSquare) {
  std::vector<Event> ev;
  std::vector<io::Box> gt;
  test::MakeCrossingSquare({}, &ev, &gt);
  ObstacleInputs in;
  in.events = EventSpan(ev.data(), ev.size());
  in.camera = CameraModel(346, 260, 255.0, 255.0, 172.5, 129.5);
  in.keep_images = true;
  for (ObstacleMethod m : {ObstacleMethod::kMreq, ObstacleMethod::kFast, ObstacleMethod::kFalanga}) {
    ObstacleParams p;
    p.method = m;
    p.window.n = 40;
    p.fixed_window_us = 5000;
    auto w = RunObstacleDetector(in, p);
    ASSERT_TRUE(w.ok()) << w.status().message();
    const eval::ObstacleScore s = eval::ScoreObstacleWindows(*w, gt);
    EXPECT_GT(s.nor, 3u) << ObstacleMethodName(m);
    EXPECT_EQ(s.nod, s.nor) << ObstacleMethodName(m);
    // The filtered images (mreq, fast) keep the square well above the noise;
    // falanga's thresholded time image keeps late noise events at full height.
    EXPECT_GT(s.chi_mean, m == ObstacleMethod::kFalanga ? -0.1 : 0.25) << ObstacleMethodName(m);
    // The windows tile the recording.
    for (size_t i = 1; i < w->size(); ++i) EXPECT_EQ((*w)[i].t0_us, (*w)[i - 1].t1_us);
  }
  ObstacleParams bad;
  bad.mean_filter = 4;
  EXPECT_FALSE(RunObstacleDetector(in, bad).ok());
}

}  // namespace
}  // namespace saccade::detect
