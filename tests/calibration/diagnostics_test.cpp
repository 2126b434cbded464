// Calibration diagnostics with exact answers: synthetic views of a known rig give
// zero residuals and rows, counted coverage, and the transfer and parallax of
// plane-induced transfers; on OpenCV's samples the residuals give the per-view errors.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/diagnostics.h"
#include "calibration/event_rgb.h"
#include "tests/support/test_data.h"

namespace saccade::calib {
namespace {

const CheckerboardOptions& Board() {
  static const CheckerboardOptions b = *CheckerboardOptions::Parse("9x6", 0.03);
  return b;
}

Rig TheRig() {
  Rig r;
  r.event_camera =
      CameraModel(640, 480, 560, 560, 320, 240, DistortionModel::kRadTan, {-0.1, 0.03, 0, 0, 0});
  r.rgb_camera =
      CameraModel(1280, 960, 1100, 1100, 640, 480, DistortionModel::kRadTan, {0, 0, 0, 0, 0});
  r.rgb_from_event.rotation = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
  r.rgb_from_event.translation = Eigen::Vector3d(-0.05, 0, 0);
  return r;
}

// The board in front of the event camera, tilted differently per view.
std::vector<RigidTransform> Poses() {
  std::vector<RigidTransform> out;
  for (int i = 0; i < 8; ++i) {
    RigidTransform p;
    p.rotation = (Eigen::AngleAxisd(0.3 * std::sin(i), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(0.25 * std::cos(1.7 * i), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    p.translation = Eigen::Vector3d(-0.12 + 0.02 * (i % 3), -0.08 + 0.02 * (i % 2), 0.5 + 0.03 * i);
    out.push_back(p);
  }
  return out;
}

CornerView View(const CameraModel& c, const RigidTransform& cam_from_board,
                const std::string& name) {
  CornerView v;
  v.name = name;
  v.image_size = cv::Size(c.width(), c.height());
  v.found = true;
  for (const auto& p : Board().corner_positions()) {
    const auto px = c.project(cam_from_board.apply(p));
    v.corners.emplace_back(static_cast<float>(px->x()), static_cast<float>(px->y()));
  }
  return v;
}

TEST(CalibrationDiagnostics, ExactViewsHaveNoResidualsAndShareRectifiedRows) {
  const Rig rig = TheRig();
  std::vector<CornerView> ev, rgb;
  const auto poses = Poses();
  for (size_t i = 0; i < poses.size(); ++i) {
    ev.push_back(View(rig.event_camera, poses[i], "v" + std::to_string(i)));
    rgb.push_back(View(rig.rgb_camera, rig.rgb_from_event * poses[i], "v" + std::to_string(i)));
  }
  const auto s = CalibrateStereo(ev, rgb, Board());
  ASSERT_TRUE(s.ok()) << s.status().message();
  const auto res = Residuals(s->first, ev, Board());
  ASSERT_EQ(res.size(), ev.size());
  for (size_t i = 0; i < res.size(); ++i) {
    EXPECT_EQ(res[i].name, s->first.views[i]);
    EXPECT_NEAR(res[i].rms_px, s->first.per_view_rms_px[i], 1e-6);
    EXPECT_LT(res[i].rms_px, 1e-3);
    EXPECT_EQ(res[i].detected.size(), 54u);
  }
  EXPECT_LT(RectifiedRowErrorPx(*s, ev, rgb), 1e-2);
  // The event + RGB calibration of the same views: its rig keeps the offset the poses were paired with.
  std::vector<PosePair> pairs(ev.size());
  for (size_t i = 0; i < ev.size(); ++i) pairs[i].event = ev[i], pairs[i].rgb = rgb[i], pairs[i].rgb_time_offset_us = -1234;
  const auto er = CalibrateEventRgb(pairs, Board());
  ASSERT_TRUE(er.ok()) << er.status().message();
  EXPECT_EQ(er->rig().rgb_time_offset_us, -1234);
  EXPECT_LT(er->transfer_error_px, 1e-2);
  // The picture: a bright dot at one corner in each camera (the RGB image at half
  // size) lands on the same row of both rectified halves.
  cv::Mat a = cv::Mat::zeros(480, 640, CV_8U), b = cv::Mat::zeros(480, 640, CV_8U);
  cv::circle(a, cv::Point(cvRound(ev[3].corners[20].x), cvRound(ev[3].corners[20].y)), 2, cv::Scalar(255), -1);
  cv::circle(b, cv::Point(cvRound(rgb[3].corners[20].x / 2), cvRound(rgb[3].corners[20].y / 2)), 2, cv::Scalar(255), -1);
  const cv::Mat pair = RectifiedPair(*s, a, b);
  ASSERT_EQ(pair.size(), cv::Size(1280, 480));
  cv::Mat grey;
  cv::cvtColor(pair, grey, cv::COLOR_BGR2GRAY);
  cv::Point pa, pb;
  cv::minMaxLoc(grey(cv::Rect(0, 0, 640, 480)), nullptr, nullptr, nullptr, &pa);
  cv::minMaxLoc(grey(cv::Rect(640, 0, 640, 480)), nullptr, nullptr, nullptr, &pb);
  EXPECT_GT(grey.at<uchar>(pa), 150);
  EXPECT_GT(grey(cv::Rect(640, 0, 640, 480)).at<uchar>(pb), 150);
  EXPECT_NEAR(pa.y, pb.y, 2);
  // One corner moved by 3 px down in one RGB view: its rows disagree by about that much.
  rgb[2].corners[10].y += 3;
  const double moved = RectifiedRowErrorPx(*s, ev, rgb);
  EXPECT_GT(moved, 1.0 / (8 * 54));
  EXPECT_LT(moved, 4.0 / (8 * 54));
}

TEST(CalibrationDiagnostics, CoverageCountsCornersPerCell) {
  CornerView v;
  v.found = true;
  v.corners = {{1, 1}, {2, 2}, {639, 479}, {320, 10}, {-5, 3}};
  CornerView missing;
  missing.corners = {{1, 1}};  // not found: not counted
  const cv::Mat m = CoverageMap({v, missing}, cv::Size(640, 480), 4, 3);
  ASSERT_EQ(m.rows, 3);
  ASSERT_EQ(m.cols, 4);
  EXPECT_EQ(m.at<int>(0, 0), 2);
  EXPECT_EQ(m.at<int>(2, 3), 1);
  EXPECT_EQ(m.at<int>(0, 2), 1);
  EXPECT_EQ(cv::sum(m)[0], 4);  // the point outside the image is left out
  EXPECT_DOUBLE_EQ(CoverageFraction(m), 3.0 / 12.0);
}

TEST(CalibrationDiagnostics, TransferAndParallax) {
  const Rig rig = TheRig();
  detect::BoxTransfer plane;
  plane.depth_m = 2.0;
  const cv::Mat map = TransferMap(rig, plane);
  ASSERT_EQ(map.size(), cv::Size(640, 480));
  for (const cv::Point px : {cv::Point(0, 0), cv::Point(320, 240), cv::Point(600, 400)}) {
    const auto p = detect::TransferPoint(Eigen::Vector2d(px.x, px.y), rig, plane);
    ASSERT_TRUE(p);
    EXPECT_FLOAT_EQ(map.at<cv::Vec2f>(px)[0], static_cast<float>(p->x()));
    EXPECT_FLOAT_EQ(map.at<cv::Vec2f>(px)[1], static_cast<float>(p->y()));
  }
  // On the plane there is no parallax; off it, f_rgb |t_x| |1/Z - 1/Z0| at the centre
  // (1100 * 0.05 * (1/1 - 1/2) = 27.5 px), a little more towards the edges.
  EXPECT_LT(ParallaxPx(rig, plane, 2.0), 1e-6);
  const double p1 = ParallaxPx(rig, plane, 1.0);
  EXPECT_GT(p1, 27.0);
  EXPECT_LT(p1, 30.0);
  detect::BoxTransfer inf;
  inf.at_infinity = true;
  EXPECT_NEAR(ParallaxPx(rig, inf, 1e9), 0.0, 1e-3);
  EXPECT_GT(ParallaxPx(rig, inf, 10.0), 5.4);  // 1100 * 0.05 / 10
}

TEST(CalibrationDiagnostics, ResidualsOfOpenCvsSamplesGiveThePerViewErrors) {
  std::vector<std::string> paths;
  for (int i : {1, 2, 3, 4, 5, 6}) {
    char name[40];
    std::snprintf(name, sizeof(name), "opencv_stereo/left%02d.jpg", i);
    paths.push_back(test::RealData(name));
  }
  const auto board = *CheckerboardOptions::Parse("9x6", 1.0);
  const auto views = DetectCornersInFiles(paths, board, Detector::kSectorBased);
  ASSERT_TRUE(views.ok());
  const auto m = CalibrateMono(*views, board);
  ASSERT_TRUE(m.ok());
  const auto res = Residuals(*m, *views, board);
  ASSERT_EQ(res.size(), m->views.size());
  for (size_t i = 0; i < res.size(); ++i)
    EXPECT_NEAR(res[i].rms_px, m->per_view_rms_px[i], 1e-4) << res[i].name;
}

}  // namespace
}  // namespace saccade::calib
