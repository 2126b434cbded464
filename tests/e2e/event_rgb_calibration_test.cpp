// Event + RGB calibration end to end on a small calibration-rig sequence: the
// simulator's rig is the ground truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli/cli_app.h"
#include "engine/sim/scenario.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

TEST(EventRgbCalibration, SmallRigRecoversTheSimulatedRig) {
  const std::string dir = test::ScratchDir("") + "/rig";
  const sim::Scenario* s = sim::FindScenario("calibration-rig");
  ASSERT_NE(s, nullptr);
  sim::ScenarioParams p;
  p.seed = 3;
  p.options = {{"poses", "6"}, {"hold_s", "0.3"}, {"move_s", "0.2"}, {"scale", "0.5"}};
  ASSERT_TRUE(sim::Generate(*s, p, dir, Progress()).ok());
  std::ostringstream out, err;
  const std::string rig = dir + "/calibrated.json";
  ASSERT_EQ(cli::RunCli({"saccade-cli", "calibrate", "event-rgb", "--session", dir + "/session.saccade", "--json", "-o",
                         rig, "--cache-dir", dir + "/cache"},
                        out, err),
            0)
      << err.str();
  const auto j = nlohmann::json::parse(out.str());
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
}

}  // namespace
}  // namespace saccade
