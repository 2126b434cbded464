// Scenarios end to end at reduced size: determinism, ground truth consistency.
#include "engine/sim/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "engine/session/open_input.h"

#include "engine/io/boxes.h"
#include "engine/io/frames.h"
#include "engine/io/native_cache.h"
#include "engine/io/open.h"
#include "engine/io/sensors.h"
#include "tests/support/test_data.h"

namespace saccade::sim {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// FNV-1a of every file under dir, by relative path.
std::map<std::string, uint64_t> Hashes(const std::string& dir) {
  std::map<std::string, uint64_t> h;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string bytes = Slurp(e.path());
    h[fs::relative(e.path(), dir).string()] = io::Fnv1a64(bytes.data(), bytes.size());
  }
  return h;
}

ScenarioParams Small(unsigned seed, double duration) {
  ScenarioParams p;
  p.seed = seed;
  p.duration_s = duration;
  p.options["scale"] = "0.25";
  return p;
}

Status Gen(const std::string& name, const ScenarioParams& p, const std::string& dir) {
  return Generate(*FindScenario(name), p, dir, Progress());
}

TEST(ScenarioTest, SameSeedGivesByteIdenticalSequences) {
  const std::string a = test::ScratchDir("a"), b = test::ScratchDir("b"), c = test::ScratchDir("c");
  ASSERT_TRUE(Gen("slider", Small(3, 0.3), a).ok());
  ASSERT_TRUE(Gen("slider", Small(3, 0.3), b).ok());
  ASSERT_TRUE(Gen("slider", Small(4, 0.3), c).ok());
  const auto ha = Hashes(a), hb = Hashes(b), hc = Hashes(c);
  EXPECT_EQ(ha, hb);
  ASSERT_TRUE(ha.count("events.sxc"));
  EXPECT_NE(ha.at("events.sxc"), hc.at("events.sxc"));  // another seed: other noise
  for (const char* f : {"session.saccade", "rig.json", "gt/boxes.csv", "gt/ttc.csv", "frames/images.txt"})
    EXPECT_TRUE(ha.count(f)) << f;
}

TEST(ScenarioTest, ForwardCollisionGroundTruthIsConsistent) {
  const std::string dir = test::ScratchDir("");
  ScenarioParams p = Small(1, 0.4);
  p.options["rgb"] = "false";
  ASSERT_TRUE(Gen("forward-collision", p, dir).ok());
  // TTC = distance / closing speed on every row; the start distance is the braking plan's.
  std::ifstream f(dir + "/gt/ttc.csv");
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "t_us,ttc_s,distance_m,closing_speed_mps");
  int rows = 0;
  double first_distance = -1;
  while (std::getline(f, line)) {
    double t, ttc, d, v;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &ttc, &d, &v), 4) << line;
    EXPECT_NEAR(ttc, d / v, 1e-6 * ttc);
    if (rows == 0) first_distance = d;
    ++rows;
  }
  EXPECT_EQ(rows, 401);  // every ms
  // 0.4 s shorter than the 2 s braking: braking from the start, 8^2 / (2 x 4) + 5 m.
  EXPECT_NEAR(first_distance, 13.0, 1e-9);
  auto boxes = io::ReadBoxesCsv(dir + "/gt/boxes.csv");
  ASSERT_TRUE(boxes.ok());
  int lead_event = 0, lead_rgb = 0;
  for (const auto& b : *boxes) {
    if (b.track_id != 1) continue;
    (b.camera == "event" ? lead_event : lead_rgb)++;
  }
  EXPECT_EQ(lead_event, 401);
  EXPECT_EQ(lead_rgb, 401);
  io::OpenOptions o;
  o.use_cache = false;
  auto rec = OpenEventInput(dir + "/session.saccade", o);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ((*rec)->info.width, 320);
  EXPECT_GT((*rec)->events.size(), 1000u);
  EXPECT_LT((*rec)->info.t_last_us, 400000);
}

TEST(ScenarioTest, VentralLandingFollowsItsDivergenceRamp) {
  const std::string dir = test::ScratchDir("");
  ScenarioParams p = Small(2, 1.0);
  ASSERT_TRUE(Gen("ventral-landing", p, dir).ok());
  // D(t) = 0.02 + 0.13 t / T with T = 1 s: TTC = 1 / D every ms, h = h0 exp(-(0.02 t + 0.065 t^2)).
  std::ifstream f(dir + "/gt/ttc.csv");
  std::string line;
  std::getline(f, line);
  int rows = 0;
  while (std::getline(f, line)) {
    double t, ttc, d, v;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &ttc, &d, &v), 4) << line;
    const double ts = t * 1e-6;
    EXPECT_NEAR(1.0 / ttc, 0.02 + 0.13 * ts, 1e-9) << line;
    EXPECT_NEAR(d, 8.0 * std::exp(-(0.02 * ts + 0.065 * ts * ts)), 1e-9) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 1001);
  std::ifstream g(dir + "/gt/divergence.csv");
  std::getline(g, line);
  EXPECT_EQ(line, "t0_us,t1_us,divergence_per_s");
  std::vector<double> per_batch;
  while (std::getline(g, line)) {
    long long t0, t1;
    double dv;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lld,%lf", &t0, &t1, &dv), 3) << line;
    EXPECT_EQ(t1 - t0, 500000);
    EXPECT_NEAR(dv, 0.02 + 0.13 * (t0 + 250000) * 1e-6, 1e-9);
    per_batch.push_back(dv);
  }
  EXPECT_EQ(per_batch.size(), 2u);
  // The warm-up: the first batch is as dense as a camera already moving makes it, not empty.
  io::OpenOptions o;
  o.use_cache = false;
  auto rec = OpenEventInput(dir + "/session.saccade", o);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  const EventSpan all = (*rec)->events.span();
  ASSERT_GT(all.size(), 1000u);
  EXPECT_GE(all.front().t_us, 0);
  EXPECT_GT(all.slice(0, 100000).size(), all.size() / 40);
}

TEST(ScenarioTest, CalibrationRigWritesEveryCornerOfEveryPose) {
  const std::string dir = test::ScratchDir("");
  ScenarioParams p;
  p.seed = 2;
  p.options = {{"poses", "4"}, {"hold_s", "0.05"}, {"move_s", "0.05"}, {"scale", "0.25"}};
  ASSERT_TRUE(Gen("calibration-rig", p, dir).ok());
  std::ifstream f(dir + "/gt/corners.csv");
  std::string line;
  std::getline(f, line);
  int rows = 0;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, 4 * 2 * 54);  // 4 poses, 2 cameras, 9 x 6 corners
  auto session = ReadSessionFile(dir + "/session.saccade");
  ASSERT_TRUE(session.ok());
  EXPECT_EQ(session->board["inner_cols"], 9);
  EXPECT_EQ(session->board["inner_rows"], 6);
  EXPECT_EQ(session->gt.at("poses"), "gt/poses.csv");
  auto frames = io::OpenFrames(session->source("frames"));
  ASSERT_TRUE(frames.ok()) << frames.status().ToString();
  EXPECT_EQ((*frames)->width(), 360);  // 1440 at scale 0.25
}

TEST(ScenarioTest, DroneObstacleWritesImuDepthOdometryAndPositions) {
  const std::string dir = test::ScratchDir("");
  ScenarioParams p = Small(5, 0.6);
  p.options["throw_at_s"] = "0.1";
  p.options["scale"] = "0.5";
  ASSERT_TRUE(Gen("drone-obstacle", p, dir).ok());
  auto imu = io::ReadImuCsv(dir + "/imu.csv");
  ASSERT_TRUE(imu.ok()) << imu.status().ToString();
  EXPECT_EQ(imu->size(), 121u);  // 200 Hz over 0.6 s
  double g = 0;
  for (const auto& s : *imu)
    g += std::sqrt(s.accel_m_s2[0] * s.accel_m_s2[0] + s.accel_m_s2[1] * s.accel_m_s2[1] + s.accel_m_s2[2] * s.accel_m_s2[2]);
  EXPECT_NEAR(g / imu->size(), 9.81, 0.3);  // hovering: the accelerometer reads gravity
  auto odom = io::ReadOdometryCsv(dir + "/odometry.csv");
  ASSERT_TRUE(odom.ok());
  EXPECT_EQ(odom->size(), 10u);  // 15 Hz
  auto depth = io::OpenFrames(dir + "/depth");
  ASSERT_TRUE(depth.ok()) << depth.status().ToString();
  EXPECT_EQ(depth->get()->size(), 28u);  // 45 Hz
  auto d0 = depth->get()->read(10);
  ASSERT_TRUE(d0.ok());
  EXPECT_EQ(d0->type(), CV_16UC1);
  EXPECT_TRUE(fs::exists(dir + "/gt/positions.csv"));
}

TEST(ScenarioTest, OptionsAreValidated) {
  ScenarioParams p;
  p.options["speed"] = "3";
  Status st = Gen("slider", p, test::ScratchDir(""));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("speed_mm_s"), std::string::npos) << st.message();
  p.options = {{"speed_mm_s", "fast"}};
  st = Gen("slider", p, test::ScratchDir(""));
  EXPECT_NE(st.message().find("must be a number"), std::string::npos) << st.message();
  p.options = {{"threshold_pos", "-1"}};
  EXPECT_FALSE(Gen("slider", p, test::ScratchDir("")).ok());
  EXPECT_EQ(Scenarios().size(), 6u);
}

TEST(ScenarioTest, CancelStopsGeneration) {
  int calls = 0;
  Progress stop([&](double, const std::string&) { return ++calls < 3; });
  const Status st = Generate(*FindScenario("slider"), Small(1, 0.5), test::ScratchDir(""), stop);
  EXPECT_EQ(st.code(), StatusCode::kCancelled);
}

// Two workstations (or two tests) asking for the same demo at once: both get the
// complete sequence, nothing half-written is ever visible, no temporary is left.
TEST(ScenarioTest, GenerateOnceIsSafeWhenRacedAndReusesTheResult) {
  namespace fs = std::filesystem;
  const std::string parent = test::ScratchDir("");
  const std::string dir = parent + "/demo";
  Status a, b;
  std::thread ta([&] { a = GenerateOnce(*FindScenario("slider"), Small(3, 0.3), dir, Progress()); });
  std::thread tb([&] { b = GenerateOnce(*FindScenario("slider"), Small(3, 0.3), dir, Progress()); });
  ta.join();
  tb.join();
  ASSERT_TRUE(a.ok()) << a.ToString();
  ASSERT_TRUE(b.ok()) << b.ToString();
  const auto first = Hashes(dir);
  EXPECT_TRUE(first.count("session.saccade"));
  EXPECT_TRUE(first.count("events.sxc"));
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(parent)) entries.push_back(e.path().filename().string());
  EXPECT_EQ(entries, std::vector<std::string>{"demo"});
  // Asked again, it is not generated again.
  int calls = 0;
  ASSERT_TRUE(GenerateOnce(*FindScenario("slider"), Small(3, 0.3), dir,
                           Progress([&](double, const std::string&) { return ++calls > 0; }))
                  .ok());
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(Hashes(dir), first);
}

}  // namespace
}  // namespace saccade::sim
