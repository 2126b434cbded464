// saccade-cli calibrate stereo on OpenCV's stereo samples, in process.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli/cli_app.h"
#include "calibration/rig_files.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

std::vector<std::string> Args(const std::string& out, const std::string& detector) {
  std::vector<std::string> a = {"saccade-cli", "calibrate", "stereo", "--board", "9x6", "--square", "1",
                                "--detector", detector, "--json", "-o", out, "--left"};
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) a.push_back(test::RealData("opencv_stereo/left" + std::string(i < 10 ? "0" : "") + std::to_string(i) + ".jpg"));
  a.push_back("--right");
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) a.push_back(test::RealData("opencv_stereo/right" + std::string(i < 10 ? "0" : "") + std::to_string(i) + ".jpg"));
  return a;
}

TEST(CalibrateCli, StereoJsonAndRigFile) {
  const std::string rig = test::ScratchDir("") + "/rig.yml";
  std::ostringstream out, err;
  ASSERT_EQ(cli::RunCli(Args(rig, "classic"), out, err), 0) << err.str();
  const auto j = nlohmann::json::parse(out.str());
  EXPECT_NEAR(j["left"]["rms_px"].get<double>(), 0.408, 0.002);
  EXPECT_NEAR(j["right"]["rms_px"].get<double>(), 0.458, 0.002);
  EXPECT_EQ(j["left"]["per_view_rms_px"].size(), 13u);
  EXPECT_EQ(j["left"]["used_views"].size(), 13u);
  EXPECT_EQ(j["left"]["K"].size(), 3u);
  EXPECT_EQ(j["left"]["dist"].size(), 5u);
  // OpenCV's stereoCalibrate (intrinsics held) starts the joint refinement, whose figures these are.
  const auto& joint = j["stereo"]["joint_refinement"];
  EXPECT_TRUE(joint["done"].get<bool>());
  EXPECT_NEAR(joint["opencv_rms_px"].get<double>(), 0.4469, 0.002);
  EXPECT_NEAR(j["stereo"]["rms_px"].get<double>(), 0.4483, 0.002);
  EXPECT_EQ(j["stereo"]["T"].size(), 3u);
  EXPECT_NEAR(j["stereo"]["T"][0].get<double>(), -3.3297, 0.003);
  EXPECT_EQ(joint["first"]["K"].size(), 3u);
  EXPECT_EQ(joint["first"]["std"]["dist"].size(), 5u);
  EXPECT_GT(joint["rotation_std_deg"][1].get<double>(), 0.0);
  // Each pair's weight in the fit: the poor pair 02 (the second) counts least in both cameras.
  for (const char* cam : {"first", "second"}) {
    const auto w = joint["view_weights"][cam].get<std::vector<double>>();
    ASSERT_EQ(w.size(), 13u) << cam;
    EXPECT_EQ(std::min_element(w.begin(), w.end()) - w.begin(), 1) << cam;
    EXPECT_LT(w[1], 0.5) << cam;
  }
  EXPECT_EQ(j["stereo"]["outlier_views"], nlohmann::json::array({"left02.jpg"}));
  EXPECT_GT(j["stereo"]["epipolar_px"].get<double>(), 0.0);
  EXPECT_EQ(j["detector"]["left02.jpg"], "classic");
  const auto r = calib::ReadRigFile(rig);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_NEAR(r->rgb_from_event.translation.x(), -3.3297, 0.003);
  EXPECT_NEAR(r->event_camera.fx(), joint["first"]["K"][0][0].get<double>(), 1e-9);  // the rig holds the refined cameras
}

TEST(CalibrateCli, MismatchedInputsAreUsageErrors) {
  std::ostringstream out, err;
  auto a = Args(test::ScratchDir("") + "/rig.txt", "classic");
  EXPECT_NE(cli::RunCli(a, out, err), 0);
  EXPECT_NE(err.str().find(".json"), std::string::npos) << err.str();
  a = Args(test::ScratchDir("") + "/rig.json", "classic");
  a.pop_back();  // one right image fewer
  std::ostringstream out2, err2;
  EXPECT_NE(cli::RunCli(a, out2, err2), 0);
  EXPECT_NE(err2.str().find("pairs"), std::string::npos) << err2.str();
}

}  // namespace
}  // namespace saccade

namespace saccade {
namespace {

TEST(CalibrateCli, ModelFlagsHoldTheirCoefficients) {
  const std::string dir = test::ScratchDir("");
  auto args = Args(dir + "/rig.json", "sb");
  args.insert(args.begin() + 3, {"--fix-k3", "--zero-tangential"});
  std::ostringstream out, err;
  ASSERT_EQ(cli::RunCli(args, out, err), 0) << err.str();
  const auto j = nlohmann::json::parse(out.str());
  for (const char* cam : {"left", "right"}) {
    const auto d = j[cam]["dist"].get<std::vector<double>>();
    ASSERT_EQ(d.size(), 5u);
    EXPECT_EQ(d[2], 0.0) << cam;  // p1
    EXPECT_EQ(d[3], 0.0) << cam;  // p2
    EXPECT_EQ(d[4], 0.0) << cam;  // k3
  }
  const auto rig = calib::ReadRigFile(dir + "/rig.json");
  ASSERT_TRUE(rig.ok());
  EXPECT_EQ(rig->event_camera.distortion_coeffs()[4], 0.0);  // the joint refinement holds them too
  EXPECT_EQ(rig->rgb_camera.distortion_coeffs()[2], 0.0);
}

TEST(CalibrateCli, ConvertBetweenRigFormatsIncludingMatlabsExport) {
  const std::string dir = test::ScratchDir("");
  {
    std::ofstream f(dir + "/stereoParams.json");
    f << R"({"CameraParameters1": {"IntrinsicMatrix": [[500, 0, 0], [0, 500, 0], [321, 241, 1]],
              "RadialDistortion": [0.1, -0.05], "ImageSize": [480, 640]},
            "CameraParameters2": {"IntrinsicMatrix": [[900, 0, 0], [0, 900, 0], [641, 481, 1]],
              "RadialDistortion": [0, 0], "ImageSize": [960, 1280]},
            "RotationOfCamera2": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "TranslationOfCamera2": [-120, 0, 0],
            "WorldUnits": "millimeters"})";
  }
  std::ostringstream out, err;
  ASSERT_EQ(cli::RunCli({"saccade-cli", "calibrate", "convert", dir + "/stereoParams.json", dir + "/rig.yml"}, out, err), 0)
      << err.str();
  EXPECT_NE(out.str().find("baseline 0.12"), std::string::npos) << out.str();
  const auto rig = calib::ReadRigFile(dir + "/rig.yml");
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  EXPECT_DOUBLE_EQ(rig->event_camera.cx(), 320);
  EXPECT_DOUBLE_EQ(rig->rgb_camera.cy(), 480);
  EXPECT_DOUBLE_EQ(rig->rgb_from_event.translation.x(), -0.12);
  std::ostringstream out2, err2;
  EXPECT_NE(cli::RunCli({"saccade-cli", "calibrate", "convert", dir + "/missing.json", dir + "/x.yml"}, out2, err2), 0);
  EXPECT_NE(err2.str().find("missing.json"), std::string::npos) << err2.str();
  std::ostringstream out3, err3;
  EXPECT_NE(cli::RunCli({"saccade-cli", "calibrate", "convert", dir + "/rig.yml", dir + "/x.txt"}, out3, err3), 0);
  EXPECT_NE(err3.str().find("x.txt"), std::string::npos) << err3.str();
}

}  // namespace
}  // namespace saccade
