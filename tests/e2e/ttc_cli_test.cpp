// saccade-cli ttc end to end, in process: a synthetic looming recording with a
// known TTC and a fixed box, every method's summary, the CSV, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/cli/cli_app.h"
#include "engine/io/writers.h"
#include "tests/support/motion_generators.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

// Writes events as a 320x240 CSV recording.
std::string WriteRecording(const std::vector<Event>& events, const std::string& path) {
  io::WriteInput in;
  in.events = EventSpan(events.data(), events.size());
  in.width = 320;
  in.height = 240;
  EXPECT_TRUE(io::WriteCsv(path, in).ok());
  return path;
}

// A 320x240 recording of rings on a plane approaching with TTC 1.25 s at t_ref.
// No camera is given, so the CLI uses pixels about the image centre: the scene's
// principal point is put there and a_z (1/s) is the same.
std::string LoomingRecording(const std::string& dir) {
  static const std::string path = [&] {
    test::LoomingScene sc;
    sc.frame = {400, 400, 159.5, 119.5};
    sc.a_z = 0.8;
    sc.rings = 16;
    sc.span_s = 0.3;
    sc.t_ref_us = 500000;
    return WriteRecording(test::LoomingEvents(sc), dir + "/looming.csv");
  }();
  return path;
}

nlohmann::json RunJson(const std::vector<std::string>& args, int* code = nullptr) {
  std::ostringstream out, err;
  std::vector<std::string> argv = {"saccade-cli"};
  argv.insert(argv.end(), args.begin(), args.end());
  const int c = cli::RunCli(argv, out, err);
  if (code) *code = c;
  if (c != 0) return nlohmann::json{{"error", err.str()}};
  return nlohmann::json::parse(out.str());
}

TEST(TtcCli, SingleEstimateRecoversTheDivergence) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = LoomingRecording(dir);
  for (const std::string method : {"ettc", "ettc-cmax", "cmax-tv-affine", "cmax-affine", "scaling"}) {
    const auto j = RunJson({"ttc", rec, "--box", "20,10,300,230", "--single", "--method", method, "--json",
                            "--size", "320x240", "--cache-dir", dir + "/cache"});
    ASSERT_FALSE(j.contains("error")) << j.dump();
    EXPECT_EQ(j["estimates"], 1);
    EXPECT_NEAR(j["a_z"].get<double>(), 0.8, 0.04) << method;
    EXPECT_DOUBLE_EQ(j["divergence"].get<double>(), j["a_z"].get<double>());
    EXPECT_NEAR(j["ttc_s"].get<double>(), 1.25, 0.07) << method;
    EXPECT_NEAR(j["t_us"].get<double>(), 500000, 2000) << method;
    EXPECT_GT(j["median_runtime_ms"].get<double>(), 0.0);
  }
}

TEST(TtcCli, ACmaxSolveThatDidNotConvergeIsNoEstimate) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = LoomingRecording(dir);
  for (const std::string method : {"ettc-cmax", "cmax-tv-affine", "cmax-affine", "scaling"}) {
    const auto j = RunJson({"ttc", rec, "--box", "20,10,300,230", "--single", "--method", method, "--json", "--size",
                            "320x240", "--cache-dir", dir + "/cache", "--cmax-iterations", "1"});
    ASSERT_FALSE(j.contains("error")) << j.dump();
    EXPECT_FALSE(j["valid"].get<bool>()) << method;
    EXPECT_TRUE(j["ttc_s"].is_null()) << method;
    EXPECT_NE(j["reason"].get<std::string>().find("CMax did not converge after 1 iterations"), std::string::npos)
        << method << ": " << j["reason"];
  }
}

TEST(TtcCli, ThePlaneFitWindowIsAnOption) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = LoomingRecording(dir);
  for (const std::string radius : {"2", "3", "4"}) {
    const auto j = RunJson({"ttc", rec, "--box", "20,10,300,230", "--single", "--flow-radius", radius, "--json",
                            "--size", "320x240", "--cache-dir", dir + "/cache"});
    ASSERT_FALSE(j.contains("error")) << j.dump();
    EXPECT_NEAR(j["a_z"].get<double>(), 0.8, 0.04) << radius;
  }
  for (const std::string radius : {"0", "17"}) {
    int code = 0;
    const auto j = RunJson({"ttc", rec, "--box", "20,10,300,230", "--single", "--flow-radius", radius, "--size",
                            "320x240", "--cache-dir", dir + "/cache"}, &code);
    EXPECT_EQ(code, 2) << radius;
    EXPECT_NE(j["error"].get<std::string>().find("flow-radius"), std::string::npos) << j.dump();
  }
}

TEST(TtcCli, SteppedWindowsWriteTheCsvAndScoreAgainstGroundTruth) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = LoomingRecording(dir);
  // Ground truth: the plane's TTC 1 / a_z(t) = 1.25 - (t - t_ref) for constant velocity.
  const std::string gt = dir + "/gt.csv";
  {
    std::ofstream f(gt);
    f << "t_us,ttc_s\n";
    for (int t = 0; t <= 1000000; t += 10000) f << t << "," << 1.25 - (t - 500000) * 1e-6 << "\n";
  }
  const std::string csv = dir + "/est.csv";
  const auto j = RunJson({"ttc", rec, "--box", "20,10,300,230", "--window-us", "200000", "--step-us", "25000",
                          "--gt", gt, "--csv", csv, "--json", "--size", "320x240", "--cache-dir", dir + "/cache"});
  ASSERT_FALSE(j.contains("error")) << j.dump();
  EXPECT_EQ(j["estimates"], 5);  // windows ending at 550, 575, 600, 625, 650 ms inside [350, 650] ms
  EXPECT_LT(j["e_ttc_percent"].get<double>(), 6.0);
  std::ifstream f(csv);
  std::string header, line;
  std::getline(f, header);
  EXPECT_EQ(header, "t_us,ttc_s,a_x,a_y,a_z,iwe_contrast,n_events,runtime_ms,valid,fallback_ttc_s,reason");
  int rows = 0;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, 5);
}

TEST(TtcCli, MethodTableListsEveryEventMethod) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = LoomingRecording(dir);
  const std::string table = dir + "/table.md";
  const auto j = RunJson({"ttc", rec, "--box", "20,10,300,230", "--single", "--method", "all", "--json", "--table",
                          table, "--size", "320x240", "--cache-dir", dir + "/cache"});
  ASSERT_FALSE(j.contains("error")) << j.dump();
  ASSERT_EQ(j["methods"].size(), 5u);  // no frames: rgb-foe is left out
  std::ifstream f(table);
  std::stringstream ss;
  ss << f.rdbuf();
  for (const char* m : {"| ettc |", "| ettc-cmax |", "| cmax-affine |", "| cmax-tv-affine |", "| scaling |"})
    EXPECT_NE(ss.str().find(m), std::string::npos) << m;
}

// 60 events scattered over a 320x240 sensor: too few for any contour.
std::string SparseRecording(const std::string& dir) {
  std::vector<Event> events;
  for (int k = 0; k < 60; ++k)
    events.emplace_back(int64_t{1000} * k, static_cast<uint16_t>((k * 53) % 320), static_cast<uint16_t>((k * 31) % 240),
                        static_cast<int8_t>(k % 2));
  return WriteRecording(events, dir + "/sparse.csv");
}

TEST(TtcCli, AnEstimateThatCannotBeMadeSaysWhyAndGivesNoNumbers) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = SparseRecording(dir);
  const auto j = RunJson({"ttc", rec, "--single", "--method", "ettc", "--json", "--size", "320x240", "--cache-dir",
                          dir + "/cache"});
  ASSERT_FALSE(j.contains("error")) << j.dump();
  EXPECT_FALSE(j["valid"].get<bool>());
  EXPECT_TRUE(j["ttc_s"].is_null());
  EXPECT_TRUE(j["divergence"].is_null());
  EXPECT_TRUE(j["a"].is_null());
  const std::string reason = j["reason"].get<std::string>();
  EXPECT_NE(reason.find("contour points"), std::string::npos) << reason;
  EXPECT_NE(reason.find("at least 40 needed"), std::string::npos) << reason;
  // The same in the batches' JSON and CSV: empty cells, the reason in the last column.
  const std::string csv = dir + "/sparse_batches.csv";
  const auto b = RunJson({"ttc", rec, "--batches-us", "30000", "--method", "ettc", "--json", "--csv", csv, "--size",
                          "320x240", "--cache-dir", dir + "/cache"});
  ASSERT_FALSE(b.contains("error")) << b.dump();
  ASSERT_EQ(b["batches"].size(), 1u);  // [0, 30) ms; the events end at 59 ms
  EXPECT_DOUBLE_EQ(b["valid_fraction"].get<double>(), 0.0);
  EXPECT_TRUE(b["batches"][0]["divergence"].is_null());
  EXPECT_TRUE(b["divergence_error_percent"]["median"].is_null());
  EXPECT_FALSE(b["batches"][0]["reason"].get<std::string>().empty());
  std::ifstream f(csv);
  std::string header, row;
  std::getline(f, header);
  std::getline(f, row);
  EXPECT_EQ(header, "method,t0_us,t1_us,n_events,divergence,ttc_s,valid,gt_divergence,error_percent,runtime_ms,reason");
  EXPECT_EQ(row.rfind("ettc,0,30000,30,,,0,,,", 0), 0u) << row;
  EXPECT_NE(row.find("contour points"), std::string::npos) << row;
  EXPECT_EQ(row.find("-1"), std::string::npos) << row;
}

TEST(TtcCli, SingleWithoutABoxTakesTheWholeSensor) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = LoomingRecording(dir);
  const auto j = RunJson({"ttc", rec, "--single", "--json", "--size", "320x240", "--cache-dir", dir + "/cache"});
  ASSERT_FALSE(j.contains("error")) << j.dump();
  EXPECT_EQ(j["box"], nlohmann::json({0, 0, 320, 240}));
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_NEAR(j["divergence"].get<double>(), 0.8, 0.04);
  // ettc says whether its registration on the LTS was kept or the sharper linear estimate.
  const std::string reg = j.value("registration", "");
  EXPECT_TRUE(reg == "applied" || reg == "kept the linear estimate (sharper)") << j.dump();
}

TEST(TtcCli, SlowEdgesHaveTheirMagnitudeSearched) {
  const std::string dir = test::ScratchDir("ttc_cli");
  test::LoomingScene sc;
  sc.frame = {400, 400, 159.5, 119.5};
  sc.a_z = 0.1;  // edges 150 px from the centre move 7.5 px over the window
  sc.rings = 16;
  sc.span_s = 0.5;
  sc.t_ref_us = 500000;
  const std::string rec = WriteRecording(test::LoomingEvents(sc), dir + "/slow_looming.csv");
  const std::vector<std::string> args = {"ttc", rec, "--single", "--json", "--size", "320x240", "--cache-dir",
                                         dir + "/cache"};
  const auto j = RunJson(args);
  ASSERT_FALSE(j.contains("error")) << j.dump();
  ASSERT_TRUE(j.contains("scale")) << j.dump();
  EXPECT_GE(j["scale"].get<double>(), 0.5);
  EXPECT_LE(j["scale"].get<double>(), 1.3);
  EXPECT_NEAR(j["divergence"].get<double>(), 0.1, 0.01);
  std::vector<std::string> off = args;
  off.push_back("--no-scale-search");
  const auto k = RunJson(off);
  ASSERT_FALSE(k.contains("error")) << k.dump();
  EXPECT_FALSE(k.contains("scale")) << k.dump();
  EXPECT_TRUE(k["valid"].get<bool>());
}

TEST(TtcCli, BatchesAreScoredAgainstTheGroundTruthDivergence) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = LoomingRecording(dir);
  // Constant velocity: a_z(t) = 1 / (1.25 - (t - t_ref)); per 100 ms batch, its value at the batch's midpoint.
  const std::string gt = dir + "/divergence.csv";
  {
    std::ofstream f(gt);
    f << "t0_us,t1_us,divergence_per_s\n" << std::setprecision(12);
    for (int t0 = 350000; t0 < 650000; t0 += 100000)
      f << t0 << "," << t0 + 100000 << "," << 1.0 / (1.25 - (t0 + 50000 - 500000) * 1e-6) << "\n";
  }
  const auto j = RunJson({"ttc", rec, "--batches-us", "100000", "--from", "350000", "--to", "650000", "--method",
                          "cmax-tv-affine", "--gt-divergence", gt, "--json", "--table", dir + "/batches.md", "--size",
                          "320x240", "--cache-dir", dir + "/cache"});
  ASSERT_FALSE(j.contains("error")) << j.dump();
  ASSERT_EQ(j["batches"].size(), 3u);
  EXPECT_EQ(j["batch_us"], 100000);
  EXPECT_EQ(j["box"], nlohmann::json({0, 0, 320, 240}));
  EXPECT_DOUBLE_EQ(j["valid_fraction"].get<double>(), 1.0);
  for (const auto& b : j["batches"]) {
    const double gt_d = b["gt_divergence"].get<double>();
    EXPECT_NEAR(gt_d, 1.0 / (1.25 - (b["t0_us"].get<double>() + 50000 - 500000) * 1e-6), 1e-9);
    EXPECT_NEAR(b["error_percent"].get<double>(),
                100 * std::fabs(b["divergence"].get<double>() - gt_d) / gt_d, 1e-9);
    EXPECT_EQ(b["t1_us"].get<int64_t>() - b["t0_us"].get<int64_t>(), 100000);
    EXPECT_GT(b["n_events"].get<int64_t>(), 1000);
  }
  EXPECT_LT(j["divergence_error_percent"]["max"].get<double>(), 8.0);
  EXPECT_LE(j["divergence_error_percent"]["median"].get<double>(), j["divergence_error_percent"]["max"].get<double>());
  // The method table, as scripts/accuracy rewrites it into docs/ACCURACY.md.
  std::ifstream table(dir + "/batches.md");
  std::string header, rule, row;
  std::getline(table, header);
  std::getline(table, rule);
  std::getline(table, row);
  EXPECT_EQ(header, "| method | batches | valid | median % | worst % | runtime median, ms |");
  char median[16];
  std::snprintf(median, sizeof(median), "%.2f", j["divergence_error_percent"]["median"].get<double>());
  EXPECT_EQ(row.rfind(std::string("| cmax-tv-affine | 3 | 100 % | ") + median + " | ", 0), 0u) << row;
  int code = 0;
  const auto e = RunJson({"ttc", rec, "--batches-us", "100000", "--single", "--size", "320x240"}, &code);
  EXPECT_NE(code, 0);
}

TEST(TtcCli, BadInputIsAClearError) {
  const std::string dir = test::ScratchDir("ttc_cli");
  const std::string rec = LoomingRecording(dir);
  int code = 0;
  auto j = RunJson({"ttc", rec, "--box", "20,10,5,230", "--size", "320x240", "--cache-dir", dir + "/cache"}, &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(j["error"].get<std::string>().find("empty"), std::string::npos);
  j = RunJson({"ttc", rec, "--size", "320x240", "--cache-dir", dir + "/cache"}, &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(j["error"].get<std::string>().find("--box"), std::string::npos);
  j = RunJson({"ttc", rec, "--box", "20,10,300,230", "--method", "magic", "--size", "320x240"}, &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(j["error"].get<std::string>().find("magic"), std::string::npos);
  j = RunJson({"ttc", rec, "--box", "20,10,300,230", "--method", "rgb-foe", "--size", "320x240", "--cache-dir",
               dir + "/cache"}, &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(j["error"].get<std::string>().find("frames"), std::string::npos);
}

}  // namespace
}  // namespace saccade
