// Event + RGB calibration end to end on a small calibration-rig sequence: the
// simulator's rig is the ground truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli/cli_app.h"
#include "engine/core/rig.h"
#include "engine/sim/scenario.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

// Generates a calibration-rig sequence (seed 3) into `dir` and runs `calibrate event-rgb --json -o
// dir/calibrated.json` on it; the JSON, or null with a test failure.
nlohmann::json GenerateAndCalibrate(const std::string& dir, const std::map<std::string, std::string>& options,
                                    const std::vector<std::string>& extra = {}) {
  const sim::Scenario* s = sim::FindScenario("calibration-rig");
  EXPECT_NE(s, nullptr);
  if (!s) return nullptr;
  sim::ScenarioParams p;
  p.seed = 3;
  p.options = options;
  const Status gen = sim::Generate(*s, p, dir, Progress());
  EXPECT_TRUE(gen.ok()) << gen.ToString();
  if (!gen.ok()) return nullptr;
  std::ostringstream out, err;
  std::vector<std::string> args{"saccade-cli", "calibrate", "event-rgb", "--session", dir + "/session.saccade", "--json",
                                "-o", dir + "/calibrated.json", "--cache-dir", dir + "/cache"};
  args.insert(args.end(), extra.begin(), extra.end());
  const int rc = cli::RunCli(args, out, err);
  EXPECT_EQ(rc, 0) << err.str();
  return rc == 0 ? nlohmann::json::parse(out.str()) : nlohmann::json();
}

TEST(EventRgbCalibration, SmallRigRecoversTheSimulatedRig) {
  const std::string dir = test::ScratchDir("") + "/rig";
  const std::string rig = dir + "/calibrated.json";
  const auto j = GenerateAndCalibrate(dir, {{"poses", "6"}, {"hold_s", "0.3"}, {"move_s", "0.2"}, {"scale", "0.5"}});
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["poses"].size(), 6u);  // one still interval per pose, none from the moves
  EXPECT_GE(j["stereo"]["pairs"].size(), 5u);
  EXPECT_FALSE(j["stereo"]["joint_refinement"]["done"].get<bool>());  // 6 pairs: too few for the joint fit
  EXPECT_LT(j["event"]["rms_px"].get<double>(), 0.3);
  EXPECT_LT(j["rgb"]["rms_px"].get<double>(), 0.3);
  EXPECT_LT(j["vs_session_rig"]["translation_mm"].get<double>(), 3.0);
  EXPECT_LT(j["vs_session_rig"]["rotation_deg"].get<double>(), 0.3);
  EXPECT_LT(std::abs(j["vs_session_rig"]["event_fx_percent"].get<double>()), 1.0);
  EXPECT_LT(j["transfer_error_px"].get<double>(), 1.0);
  EXPECT_TRUE(std::filesystem::exists(rig));
  // The corners against the simulator's true corners, per camera (0.19 / 0.09 px when measured).
  EXPECT_EQ(j["corner_error_px"]["event"]["views"].get<int>(), 6);
  EXPECT_LT(j["corner_error_px"]["event"]["rms"].get<double>(), 0.3);
  EXPECT_GT(j["corner_error_px"]["event"]["rms"].get<double>(), 0.01);
  EXPECT_LT(j["corner_error_px"]["rgb"]["rms"].get<double>(), 0.2);
  // The three transfers on the same corners, mean and RMS each.
  const auto& tf = j["transfer"];
  for (const char* k : {"paper001_px", "plane_px", "infinite_homography_px"}) {
    EXPECT_GT(tf[k]["mean"].get<double>(), 0.0) << k;
    EXPECT_LE(tf[k]["mean"].get<double>(), tf[k]["rms"].get<double>()) << k;
  }
  EXPECT_DOUBLE_EQ(tf["plane_px"]["rms"].get<double>(), j["transfer_error_px"].get<double>());
  EXPECT_LT(tf["plane_px"]["rms"].get<double>(), tf["paper001_px"]["rms"].get<double>());
  EXPECT_LT(tf["paper001_px"]["rms"].get<double>(), tf["infinite_homography_px"]["rms"].get<double>());
  EXPECT_LE(j["event"]["mean_px"].get<double>(), j["event"]["rms_px"].get<double>());
  // At 20 fps every frame is exposed at the same phase of the 10 ms blink: no offset, and why.
  EXPECT_TRUE(j["time_offset_us"].is_null());
  EXPECT_NE(j["time_offset"]["reason"].get<std::string>().find("locked"), std::string::npos) << j["time_offset"];

  // The event camera alone, from the same recording (6 views: k1, k2 only, against the truth's
  // five coefficients).
  std::ostringstream out2, err2;
  ASSERT_EQ(cli::RunCli({"saccade-cli", "calibrate", "event", "--session", dir + "/session.saccade", "--json",
                         "--cache-dir", dir + "/cache"},
                        out2, err2),
            0)
      << err2.str();
  const auto e = nlohmann::json::parse(out2.str());
  EXPECT_GE(e["views_used"].get<int>(), 5);
  EXPECT_LT(std::abs(e["vs_truth"]["fx_percent"].get<double>()), 1.0);
  EXPECT_LT(std::abs(e["vs_truth"]["cx_px"].get<double>()), 3 * e["camera"]["std"]["cx"].get<double>());
  // The simulated sensor fires once per switch, so the share image is nearly binary: the corners refined
  // on the pixels' delays fit the camera better and are taken; against the true corners, measured: 0.099
  // px, against 0.23 px for the share image's.
  EXPECT_EQ(e["corners"]["used"], "latency") << e["corners"];
  EXPECT_LT(e["corners"]["latency_rms_px"].get<double>(), e["corners"]["share_rms_px"].get<double>());
  EXPECT_EQ(e["corners"]["latency_views"].get<int>(), e["views_used"].get<int>());
  EXPECT_EQ(e["corners_vs_truth"]["views"].get<int>(), e["views_used"].get<int>());
  EXPECT_LT(e["corners_vs_truth"]["rms_px"].get<double>(), 0.13);
}

// The clocks' offset from the blink: RGB frames at 23 fps sweep the phases of a 50 ms
// blink; the RGB clock runs 3.7 ms behind. Measured: -3.637 ms.
TEST(EventRgbCalibration, TheRgbClockOffsetComesFromTheBlink) {
  const std::string dir = test::ScratchDir("") + "/offset";
  const std::string rig = dir + "/calibrated.json";
  const auto j = GenerateAndCalibrate(dir, {{"poses", "6"},
                                            {"hold_s", "0.6"},
                                            {"move_s", "0.3"},
                                            {"scale", "0.5"},
                                            {"rgb_fps", "23"},
                                            {"rgb_offset_us", "-3700"},
                                            {"blink_period_ms", "50"}});
  ASSERT_TRUE(j.is_object());
  ASSERT_FALSE(j["time_offset_us"].is_null()) << j["time_offset"];
  EXPECT_NEAR(j["time_offset_us"].get<double>(), -3700, 200);
  EXPECT_GT(j["time_offset_std_us"].get<double>(), 0.0);
  EXPECT_LT(j["time_offset_std_us"].get<double>(), 100.0);
  EXPECT_EQ(j["time_offset"]["period_us"].get<int>(), 50000);
  EXPECT_NEAR(j["vs_session_rig"]["time_offset_us"].get<double>(), j["time_offset_us"].get<double>() + 3700, 1e-9);
  // The exported rig carries it.
  std::ifstream f(rig);
  const auto r = nlohmann::json::parse(f);
  EXPECT_EQ(r["rgb_time_offset_us"].get<int64_t>(), j["time_offset_us"].get<int64_t>());
}

// Fisheye lenses (the simulator's equidistant cameras) calibrated with --model equidistant;
// the flags that hold terms the model does not have are refused. Measured: RGB fx +0.007 %,
// event fx +0.71 % (event-rgb, 6 pairs), event alone +0.06 %.
TEST(EventRgbCalibration, EquidistantLensesAreCalibratedWithTheirOwnModel) {
  const std::string dir = test::ScratchDir("") + "/fisheye";
  const auto j = GenerateAndCalibrate(
      dir, {{"poses", "6"}, {"hold_s", "0.3"}, {"move_s", "0.2"}, {"scale", "0.5"}, {"lens", "equidistant"}},
      {"--model", "equidistant"});
  ASSERT_TRUE(j.is_object());
  EXPECT_LT(j["event"]["rms_px"].get<double>(), 0.3);
  EXPECT_LT(j["rgb"]["rms_px"].get<double>(), 0.15);
  EXPECT_LT(std::abs(j["vs_session_rig"]["rgb_fx_percent"].get<double>()), 0.2);
  EXPECT_LT(std::abs(j["vs_session_rig"]["event_fx_percent"].get<double>()), 2.0);
  EXPECT_LT(j["vs_session_rig"]["translation_mm"].get<double>(), 12.0);
  auto rig = ReadRigJson(dir + "/calibrated.json");
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  EXPECT_EQ(rig->event_camera.distortion_model(), DistortionModel::kEquidistant);
  EXPECT_EQ(rig->rgb_camera.distortion_coeffs().size(), 4u);

  std::ostringstream out, err;
  ASSERT_EQ(cli::RunCli({"saccade-cli", "calibrate", "event", "--session", dir + "/session.saccade", "--model",
                         "equidistant", "--json", "--cache-dir", dir + "/cache"},
                        out, err),
            0)
      << err.str();
  const auto e = nlohmann::json::parse(out.str());
  EXPECT_EQ(e["camera"]["distortion_model"], "equidistant");
  EXPECT_LT(std::abs(e["vs_truth"]["fx_percent"].get<double>()), 1.0);
  EXPECT_LT(std::abs(e["vs_truth"]["cx_px"].get<double>()), 4.0);
  // Standard deviations for every parameter, from the fit's own covariance.
  for (const char* k : {"fx", "fy", "cx", "cy"}) {
    ASSERT_TRUE(e["camera"]["std"][k].is_number()) << k;
    EXPECT_GT(e["camera"]["std"][k].get<double>(), 0.0) << k;
  }
  EXPECT_EQ(e["camera"]["std"]["dist"].size(), 4u);
  EXPECT_LT(std::abs(e["vs_truth"]["cx_px"].get<double>()), 4 * e["camera"]["std"]["cx"].get<double>());

  for (const char* flag : {"--fix-k3", "--fix-aspect", "--zero-tangential"})
    for (const char* cmd : {"event", "event-rgb"}) {
      std::ostringstream o, r;
      EXPECT_EQ(cli::RunCli({"saccade-cli", "calibrate", cmd, "--session", dir + "/session.saccade", "--model",
                             "equidistant", flag, "--cache-dir", dir + "/cache"},
                            o, r),
                2)
          << cmd << " " << flag;
      EXPECT_NE(r.str().find(std::string("leave out ") + flag), std::string::npos) << r.str();
    }
}

}  // namespace
}  // namespace saccade
