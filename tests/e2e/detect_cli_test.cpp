// saccade-cli eval coco and detect end to end, in process: COCO files with
// known AP, region proposals on a synthetic recording with known boxes, and
// bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/e2e/cli_runner.h"
#include "engine/io/boxes.h"
#include "engine/io/writers.h"
#include "tests/support/detection_scenes.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

using test::Cli;

std::string Write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

TEST(EvalCocoCli, PrintsThePycocotoolsSummaryAndJson) {
  const std::string dir = test::ScratchDir("eval_coco_cli");
  const std::string gt = Write(dir + "/gt.json", R"({"images":[{"id":1},{"id":2}],"categories":[{"id":1,"name":"car"}],
    "annotations":[{"id":1,"image_id":1,"category_id":1,"bbox":[10,10,100,100],"area":10000,"iscrowd":0},
                   {"id":2,"image_id":2,"category_id":1,"bbox":[50,50,20,20],"area":400,"iscrowd":0}]})");
  const std::string dt = Write(dir + "/dt.json", R"([{"image_id":1,"category_id":1,"bbox":[10,10,100,100],"score":0.9},
    {"image_id":2,"category_id":1,"bbox":[200,200,20,20],"score":0.8}])");
  std::string out;
  ASSERT_EQ(Cli({"eval", "coco", "--gt", gt, "--dt", dt}, &out), 0);
  std::istringstream lines(out);
  std::vector<std::string> l;
  for (std::string s; std::getline(lines, s);) l.push_back(s);
  ASSERT_EQ(l.size(), 12u) << out;
  // One of two GT found, with the first-ranked detection: AP = 51/101 ~ 0.505 at every threshold.
  EXPECT_EQ(l[0], " Average Precision  (AP) @[ IoU=0.50:0.95 | area=   all | maxDets=100 ] = 0.505");
  EXPECT_EQ(l[3], " Average Precision  (AP) @[ IoU=0.50:0.95 | area= small | maxDets=100 ] = 0.000");
  EXPECT_EQ(l[5], " Average Precision  (AP) @[ IoU=0.50:0.95 | area= large | maxDets=100 ] = 1.000");
  ASSERT_EQ(Cli({"eval", "coco", "--gt", gt, "--dt", dt, "--json", "--iou", "0.1,0.25,0.4"}, &out), 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_NEAR(j["AP"].get<double>(), 51.0 / 101.0, 1e-9);
  EXPECT_EQ(j["AP50"].get<double>(), -1);  // not among the thresholds
  EXPECT_NEAR(j["per_iou"]["0.25"].get<double>(), 51.0 / 101.0, 1e-9);
  EXPECT_EQ(j["per_category"][0]["name"], "car");
  EXPECT_EQ(j["AR100"].get<double>(), 0.5);
  // A COCO export evaluated against itself: AP 1.
  ASSERT_EQ(Cli({"eval", "coco", "--gt", gt, "--dt", gt, "--json"}, &out), 0);
  EXPECT_NEAR(nlohmann::json::parse(out)["AP"].get<double>(), 1.0, 1e-12);
}

TEST(EvalCocoCli, BadInputNamesTheLineOrElement) {
  const std::string dir = test::ScratchDir("eval_coco_cli_bad");
  const std::string gt = Write(dir + "/gt.json", "{\"images\": [\n {\"id\": 1}\n], \"categories\": [], \"annotations\": [\n {\"id\": 1,}\n]}");
  const std::string dt = Write(dir + "/dt.json", "[]");
  std::string out, err;
  EXPECT_EQ(Cli({"eval", "coco", "--gt", gt, "--dt", dt}, &out, &err), 3);
  EXPECT_NE(err.find("gt.json:4:"), std::string::npos) << err;
  const std::string gt2 = Write(dir + "/gt2.json", R"({"images":[{"id":1}],"categories":[{"id":1}],"annotations":[]})");
  const std::string dt2 = Write(dir + "/dt2.json", R"([{"image_id":5,"category_id":1,"bbox":[0,0,1,1],"score":1}])");
  EXPECT_EQ(Cli({"eval", "coco", "--gt", gt2, "--dt", dt2}, &out, &err), 3);
  EXPECT_NE(err.find("image 5"), std::string::npos) << err;
  EXPECT_EQ(Cli({"eval", "coco", "--gt", gt2, "--dt", dt2, "--max-dets", "1,10"}, &out, &err), 2);
}

// Three 20x30 checkerboard blobs drifting right at 1 px/ms for 200 ms, with
// their GT boxes (the box swept over the window's last millisecond) every ms.
TEST(DetectCli, ProposalsFindTheMovingBlobs) {
  const std::string dir = test::ScratchDir("detect_cli");
  std::vector<Event> ev;
  std::vector<io::Box> gt;
  for (int64_t t = 0; t < 200000; t += 1000) {
    for (int k = 0; k < 3; ++k) {
      const int x0 = 40 + 180 * k + static_cast<int>(t / 10000), y0 = 100 + 60 * k;
      for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 20; ++x)
          if ((x + y + t / 1000) % 4 == 0) ev.emplace_back(t + x, static_cast<uint16_t>(x0 + x), static_cast<uint16_t>(y0 + y), 1);
      io::Box b;
      b.t_us = t;
      b.track_id = k + 1;
      b.label = "blob";
      b.x = x0, b.y = y0, b.w = 20, b.h = 30;
      b.camera = "event";
      gt.push_back(b);
    }
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t_us < b.t_us; });
  io::WriteInput in;
  in.events = EventSpan(ev.data(), ev.size());
  in.width = 640, in.height = 480;
  ASSERT_TRUE(io::WriteCsv(dir + "/blobs.csv", in).ok());
  ASSERT_TRUE(io::WriteBoxesCsv(dir + "/gt.csv", gt).ok());
  std::string out, err;
  ASSERT_EQ(Cli({"detect", dir + "/blobs.csv", "--size", "640x480", "--no-cache", "--gt", dir + "/gt.csv", "--csv",
                 dir + "/dt.csv", "--window-us", "10000", "--json"},
                &out, &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["windows"], 19);  // window ends 10 ms .. 190 ms (the last event is at 199.019 ms)
  EXPECT_EQ(j["boxes"], 3 * 19);
  EXPECT_NEAR(j["eval"]["AP@0.1"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["eval"]["AP@0.5"].get<double>(), 1.0, 1e-9);
  auto dt = io::ReadBoxesCsv(dir + "/dt.csv");
  ASSERT_TRUE(dt.ok());
  ASSERT_EQ(dt->size(), 57u);
  EXPECT_EQ((*dt)[0].camera, "event");
  EXPECT_EQ((*dt)[0].label, "object");
  EXPECT_EQ((*dt)[0].h, 30);
  EXPECT_EQ(Cli({"detect", dir + "/blobs.csv", "--size", "640x480", "--no-cache", "--eps", "0"}, &out, &err), 2) << err;
  // Boxes in the RGB camera need a rig, which a bare recording has not.
  EXPECT_EQ(Cli({"detect", dir + "/blobs.csv", "--size", "640x480", "--no-cache", "--rgb-depth-m", "5"}, &out, &err), 2);
  EXPECT_NE(err.find("rig"), std::string::npos) << err;
  EXPECT_EQ(Cli({"detect", dir + "/blobs.csv", "--size", "640x480", "--no-cache", "--classifier", "hog"}, &out, &err), 2);
  EXPECT_NE(err.find("RGB frames"), std::string::npos) << err;
}

// A 20 px square crossing a static 346x260 camera at 3 px/ms, with background
// activity: paper 002's detector and both baselines find it in every window
// it is in, and say how long each window took.
TEST(DetectCli, ObstacleMethodsFindTheCrossingSquare) {
  const std::string dir = test::ScratchDir("detect_cli_obstacle");
  std::vector<Event> ev;
  std::vector<io::Box> gt;
  test::MakeCrossingSquare({}, &ev, &gt);
  io::WriteInput in;
  in.events = EventSpan(ev.data(), ev.size());
  in.width = 346, in.height = 260;
  ASSERT_TRUE(io::WriteCsv(dir + "/square.csv", in).ok());
  ASSERT_TRUE(io::WriteBoxesCsv(dir + "/gt.csv", gt).ok());
  for (const std::string method : {"mreq", "fast", "falanga"}) {
    std::string out, err;
    std::vector<std::string> args{"detect", dir + "/square.csv", "--size", "346x260", "--no-cache", "--method", method,
                                  "--gt", dir + "/gt.csv", "--csv", dir + "/" + method + ".csv", "--json"};
    // mreq's adaptive windows take N; the baselines run on fixed windows.
    const std::vector<std::string> window = method == "mreq" ? std::vector<std::string>{"--n", "30"}
                                                             : std::vector<std::string>{"--window-us", "5000"};
    args.insert(args.end(), window.begin(), window.end());
    ASSERT_EQ(Cli(args, &out, &err), 0) << err;
    const auto j = nlohmann::json::parse(out);
    const auto& e = j["eval"];
    EXPECT_GE(e["NOR"].get<int>(), 5) << method;
    EXPECT_EQ(e["NOD"], e["NOR"]) << method;
    EXPECT_EQ(e["accuracy"].get<double>(), 1.0) << method;
    EXPECT_GT(j["runtime_ms"]["mean"].get<double>(), 0.0);
    auto boxes = io::ReadBoxesCsv(dir + "/" + method + ".csv");
    ASSERT_TRUE(boxes.ok());
    EXPECT_GE(boxes->size(), e["NOD"].get<size_t>());
    EXPECT_EQ(boxes->front().label, "obstacle");
  }
  std::string out, err;
  EXPECT_EQ(Cli({"detect", dir + "/square.csv", "--size", "346x260", "--no-cache", "--method", "mreq", "--mean-filter", "4"}, &out, &err), 2);
  EXPECT_NE(err.find("odd"), std::string::npos) << err;
  EXPECT_NE(Cli({"detect", dir + "/square.csv", "--method", "sift"}, &out, &err), 0);
  // Options a method does not use are refused, naming the method.
  struct Case {
    std::vector<std::string> extra;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{
           {{"--method", "falanga", "--eps", "3"}, "--eps is not an option of --method falanga (it applies to dbscan)"},
           {{"--method", "falanga", "--min-pts", "5"}, "--min-pts is not an option of --method falanga"},
           {{"--method", "mreq", "--step-us", "1000"}, "--step-us is not an option of --method mreq"},
           {{"--method", "fast", "--iou", "0.5"}, "--iou is not an option of --method fast"},
           {{"--method", "mreq", "--min-visibility", "0.2"}, "--min-visibility is not an option of --method mreq"},
           {{"--method", "falanga", "--gt-tol-us", "10"}, "--gt-tol-us is not an option of --method falanga"},
           {{"--method", "fast", "--queue-k", "3"}, "--queue-k is not an option of --method fast (it applies to mreq)"},
           {{"--method", "falanga", "--mean-filter", "3"}, "it applies to mreq, fast"},
           {{"--method", "dbscan", "--n", "30"}, "--n is not an option of --method dbscan"},
           {{"--method", "mreq", "--window-us", "5000"}, "--window-us applies to mreq with --fixed only"},
           {{"--method", "mreq", "--fixed", "--n", "30"}, "--n sets mreq's adaptive windows, which --fixed turns off"},
       }) {
    std::vector<std::string> args{"detect", dir + "/square.csv", "--size", "346x260", "--no-cache"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    EXPECT_EQ(Cli(args, &out, &err), 2) << c.message;
    EXPECT_NE(err.find(c.message), std::string::npos) << err;
  }
}

}  // namespace
}  // namespace saccade
