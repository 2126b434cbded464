// saccade-cli calibrate event on the six real DVS128 poses of a blinking board
// (../shared/data/real/dvs128_blink): the board is found, the camera comes with its
// uncertainty, and more poses tighten it without moving it outside it.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli/cli_app.h"
#include "calibration/rig_files.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

const char* kPoses[] = {"calibration_1", "calibration_2", "calibration_3", "calibration_22", "calibration_23",
                        "calibration_24"};

nlohmann::json Calibrate(const std::vector<std::string>& poses, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"saccade-cli", "calibrate", "event", "--board", "8x4", "--square", "5.5", "--json",
                                "--no-cache", "--recordings"};
  for (const auto& p : poses) a.push_back(test::RealData("dvs128_blink/" + p + ".aedat"));
  a.insert(a.end(), extra.begin(), extra.end());
  std::ostringstream out, err;
  const int rc = cli::RunCli(a, out, err);
  EXPECT_EQ(rc, 0) << err.str();
  return rc == 0 ? nlohmann::json::parse(out.str()) : nlohmann::json();
}

TEST(CalibrateEventCli, TheRealDvs128PosesGiveACameraWithItsUncertainty) {
  const std::string dir = test::ScratchDir("dvs128");
  const auto j = Calibrate({std::begin(kPoses), std::end(kPoses)}, {"-o", dir + "/dvs128.json", "--views-dir", dir});
  ASSERT_TRUE(j.is_object());
  ASSERT_EQ(j["views"].size(), 6u);
  EXPECT_GE(j["views_used"].get<int>(), 5);
  // The DVS128's delays are too noisy on 6-9 px squares to refine the corners: refined, the camera fits
  // them worse (0.43 against 0.21 px RMS when measured), so the share image's are kept.
  EXPECT_EQ(j["corners"]["used"], "share") << j["corners"];
  EXPECT_GT(j["corners"]["latency_rms_px"].get<double>(), j["corners"]["share_rms_px"].get<double>());
  for (const auto& v : j["views"]) {
    // jAER's 30 Hz board: every pose shows the same flash period.
    EXPECT_NEAR(v["period_us"].get<double>(), 33333, 100) << v["source"];
    if (v["used"].get<bool>()) {
      EXPECT_LT(v["rms_px"].get<double>(), 0.5);
      EXPECT_LE(v["mean_px"].get<double>(), v["rms_px"].get<double>());
    }
  }
  const auto& c = j["camera"];
  EXPECT_EQ(c["width"].get<int>(), 128);
  EXPECT_LT(c["rms_px"].get<double>(), 0.4);
  EXPECT_LE(c["mean_px"].get<double>(), c["rms_px"].get<double>());
  // The source's rough focal length (87.5 px, not a ground truth) within three standard deviations; its
  // principal point is the image centre, which a real lens misses by a few pixels.
  for (const char* k : {"fx", "fy"}) {
    EXPECT_GT(c["std"][k].get<double>(), 0.0);
    EXPECT_LT(c["std"][k].get<double>(), 10.0);
    EXPECT_LT(std::abs(c[k].get<double>() - 87.5), 3 * c["std"][k].get<double>()) << k;
  }
  for (const char* k : {"cx", "cy"}) {
    EXPECT_LT(std::abs(c[k].get<double>() - 64.5), 10.0) << k;
    EXPECT_GT(c["std"][k].get<double>(), 0.0);
  }
  EXPECT_EQ(c["dist"].size(), 5u);
  // The camera file holds the event camera alone.
  auto rig = calib::ReadRigFile(dir + "/dvs128.json");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  EXPECT_FALSE(rig->has_rgb());
  EXPECT_NEAR(rig->event_camera.fx(), c["fx"].get<double>(), 1e-9);
  EXPECT_TRUE(std::filesystem::exists(dir + "/coverage.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/calibration_1.aedat.png"));
}

TEST(CalibrateEventCli, MorePosesTightenTheEstimateWithoutMovingItOutsideIt) {
  const auto all = Calibrate({std::begin(kPoses), std::end(kPoses)});
  ASSERT_TRUE(all.is_object());
  EXPECT_TRUE(all.contains("model_note"));  // six views: k1, k2 only
  std::map<std::string, std::vector<double>> stds;
  for (size_t drop = 0; drop < 6; ++drop) {
    std::vector<std::string> poses;
    for (size_t i = 0; i < 6; ++i)
      if (i != drop) poses.push_back(kPoses[i]);
    const auto five = Calibrate(poses);
    ASSERT_TRUE(five.is_object());
    for (const char* k : {"fx", "fy", "cx", "cy"}) {
      const double s5 = five["camera"]["std"][k].get<double>();
      stds[k].push_back(s5);
      EXPECT_LT(std::abs(all["camera"][k].get<double>() - five["camera"][k].get<double>()), 2 * s5)
          << k << " without " << kPoses[drop];
      if (k[0] == 'f') {
        EXPECT_LT(all["camera"]["std"][k].get<double>(), s5) << k << " without " << kPoses[drop];
      }
    }
  }
  for (auto& [k, v] : stds) {
    std::sort(v.begin(), v.end());
    EXPECT_LT(all["camera"]["std"][k].get<double>(), v[3]) << k;  // below the median of the five-pose ones
  }
}

TEST(CalibrateEventCli, AFileWithoutABlinkSaysWhy) {
  // The evt3 sample is a street scene: no blinking board in it.
  std::ostringstream out, err;
  const int rc = cli::RunCli({"saccade-cli", "calibrate", "event", "--board", "8x4", "--square", "5.5", "--no-cache",
                              "--recordings", test::RealData("sample_ncars.dat")},
                             out, err);
  EXPECT_NE(rc, 0);
  EXPECT_NE(err.str().find("sample_ncars.dat"), std::string::npos) << err.str();
  EXPECT_EQ(cli::RunCli({"saccade-cli", "calibrate", "event", "--square", "5.5", "--recordings", "x.aedat"}, out, err),
            2);
}

}  // namespace
}  // namespace saccade
