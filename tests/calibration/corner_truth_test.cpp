// Corner error against ground truth with exact answers, and the truth files' errors.
#include "calibration/corner_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "tests/support/test_data.h"

namespace saccade::calib {
namespace {

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(CornerTruth, ReadsTheFilesAndMeasuresEitherCornerOrder) {
  const std::string dir = test::ScratchDir("");
  Write(dir + "/poses.csv", "pose,t_still_begin_us,t_still_end_us,r00\n0,0,1000,1\n1,2000,3000,1\n");
  Write(dir + "/corners.csv",
        "pose,camera,corner,x,y\n0,event,0,10,10\n0,event,1,20,10\n0,event,2,30,10\n"
        "0,rgb,0,100,100\n0,rgb,1,200,100\n0,rgb,2,300,100\n"
        "1,event,0,1,1\n1,event,1,2,1\n1,event,2,3,1\n");
  const auto truth = ReadCornerTruth(dir + "/poses.csv", dir + "/corners.csv");
  ASSERT_TRUE(truth.ok()) << truth.status().message();
  ASSERT_EQ(truth->size(), 2u);
  EXPECT_EQ((*truth)[1].t0_us, 2000);
  ASSERT_EQ((*truth)[0].event.size(), 3u);
  EXPECT_EQ((*truth)[0].rgb[2], cv::Point2f(300, 100));

  std::vector<PosePair> poses(2);
  // Pose 0: found a little later than the true interval began; event corners 0.3 px right, reversed.
  poses[0].still.t0_us = 100, poses[0].still.t1_us = 900;
  poses[0].event.found = true;
  poses[0].event.corners = {{30.3f, 10}, {20.3f, 10}, {10.3f, 10}};
  poses[0].rgb.found = true;
  poses[0].rgb.corners = {{100, 100.4f}, {200, 100}, {300, 100}};
  // Pose 1: event corners 0.5 px down.
  poses[1].still.t0_us = 2100, poses[1].still.t1_us = 2800;
  poses[1].event.found = true;
  poses[1].event.corners = {{1, 1.5f}, {2, 1.5f}, {3, 1.5f}};
  const CornerError e = CornerErrors(poses, *truth);
  EXPECT_EQ(e.event_views, 2u);
  EXPECT_EQ(e.rgb_views, 1u);  // pose 1 has no true RGB corners
  EXPECT_NEAR(e.event_rms_px, std::sqrt((3 * 0.09 + 3 * 0.25) / 6), 1e-5);
  EXPECT_NEAR(e.event_max_px, 0.5, 1e-5);
  EXPECT_NEAR(e.event_bias_px.x, 0.15, 1e-5);
  EXPECT_NEAR(e.event_bias_px.y, 0.25, 1e-5);
  EXPECT_NEAR(e.rgb_rms_px, std::sqrt(0.16 / 3), 1e-5);
}

TEST(CornerTruth, MalformedFilesNameTheLine) {
  const std::string dir = test::ScratchDir("");
  Write(dir + "/poses.csv", "pose,t_still_begin_us,t_still_end_us\n0,0,1000\n");
  Write(dir + "/bad_camera.csv", "pose,camera,corner,x,y\n0,event,0,1,1\n0,ir,1,1,1\n");
  Write(dir + "/bad_pose.csv", "pose,camera,corner,x,y\n7,event,0,1,1\n");
  Write(dir + "/bad_number.csv", "pose,camera,corner,x,y\n0,event,0,abc,1\n");
  const auto a = ReadCornerTruth(dir + "/poses.csv", dir + "/bad_camera.csv");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("line 3"), std::string::npos) << a.status().message();
  const auto b = ReadCornerTruth(dir + "/poses.csv", dir + "/bad_pose.csv");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("pose 7"), std::string::npos) << b.status().message();
  const auto c = ReadCornerTruth(dir + "/poses.csv", dir + "/bad_number.csv");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("line 2"), std::string::npos) << c.status().message();
  EXPECT_FALSE(ReadCornerTruth(dir + "/missing.csv", dir + "/bad_pose.csv").ok());
}

}  // namespace
}  // namespace saccade::calib
