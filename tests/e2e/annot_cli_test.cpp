// saccade-cli annot convert / stats end to end, in process: a chain of
// conversions through every format, COCO export evaluated against itself,
// deterministic stats, and bad input that leaves the output alone.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/e2e/cli_runner.h"
#include "engine/annot/formats.h"
#include "engine/annot/saccade_json.h"
#include "engine/core/rig.h"
#include "engine/session/session_file.h"
#include "tests/support/annotation_sets.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

using test::Cli;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class AnnotCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::ScratchDir("annot_cli");
    src_ = dir_ + "/set.json";
    ASSERT_TRUE(annot::ExportAnnotations(test::SyntheticAnnotations(), src_, annot::Format::kSaccade).ok());
  }
  std::string dir_, src_;
};

TEST_F(AnnotCli, ConvertsThroughCvatAndBackExactly) {
  std::string out, err;
  ASSERT_EQ(Cli({"annot", "convert", src_, dir_ + "/a.xml"}, &out, &err), 0) << err;
  EXPECT_EQ(out, "wrote 4 objects to " + dir_ + "/a.xml (cvat-video)\n");
  ASSERT_EQ(Cli({"annot", "convert", dir_ + "/a.xml", dir_ + "/back.json"}, &out, &err), 0) << err;
  EXPECT_EQ(ReadText(dir_ + "/back.json"), ReadText(src_));
}

TEST_F(AnnotCli, EveryFormatConvertsAndCocoScoresOneAgainstItself) {
  std::string out, err;
  for (const std::string to : {"coco", "yolo", "mot", "npy", "csv"}) {
    const std::string path = dir_ + "/out_" + to + (to == "npy" ? ".npy" : to == "csv" ? ".csv" : to == "coco" ? ".json" : "");
    ASSERT_EQ(Cli({"annot", "convert", src_, path, "--to", to}, &out, &err), 0) << to << ": " << err;
    // Reading it back gives the same boxes on every frame (stats count them).
    ASSERT_EQ(Cli({"annot", "stats", path}, &out, &err), 0) << to << ": " << err;
    EXPECT_NE(out.find("camera event: 30 frames"), std::string::npos) << to << "\n" << out;
    const size_t at = out.find("total");
    ASSERT_NE(at, std::string::npos) << out;
    const std::string total = out.substr(at, out.find('\n', at) - at);
    EXPECT_EQ(total.substr(total.size() - 3), " 53") << to << "\n" << out;
  }
  ASSERT_EQ(Cli({"eval", "coco", "--gt", dir_ + "/out_coco.json", "--dt", dir_ + "/out_coco.json", "--json"}, &out), 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_NEAR(j["AP"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(j["gt_boxes"].get<int>(), 53);
}

TEST_F(AnnotCli, StatsAreIdenticalForIdenticalAnnotations) {
  std::string a, b, err;
  ASSERT_EQ(Cli({"annot", "stats", src_}, &a, &err), 0) << err;
  ASSERT_EQ(Cli({"annot", "convert", src_, dir_ + "/c.xml"}, &b), 0);
  ASSERT_EQ(Cli({"annot", "stats", dir_ + "/c.xml"}, &b, &err), 0) << err;
  EXPECT_EQ(a, b);
  EXPECT_EQ(a,
            "label                 objects   tracks   shapes  keyframes    boxes\n"
            "car                         2        1        1          6       26\n"
            "person                      2        1        1          5       27\n"
            "total                       4        2        2         11       53\n"
            "camera event: 30 frames\n");
}

// The simulator's boxes CSV names each row's camera; one track is on both.
void WriteTwoCameraBoxes(const std::string& path) {
  std::ofstream(path) << "t_us,track_id,class,x,y,w,h,score,camera\n"
                         "0,7,cyclist,100,50,20,40,1,event\n"
                         "50000,7,cyclist,104,50,20,40,1,event\n"
                         "0,7,cyclist,1279,120,45,90,1,rgb\n"
                         "50000,7,cyclist,1270,120,45,90,1,rgb\n";
}

TEST_F(AnnotCli, CameraSelectsTheRowsOfThatCameraOnly) {
  std::string out, err;
  const std::string csv = dir_ + "/boxes2.csv";
  WriteTwoCameraBoxes(csv);
  ASSERT_EQ(Cli({"annot", "convert", csv, dir_ + "/ev.json", "--camera", "event"}, &out, &err), 0) << err;
  auto a = annot::ImportAnnotations(dir_ + "/ev.json");
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->annotations.objects.size(), 1u);
  for (const auto& k : a->annotations.objects[0].keyframes) EXPECT_LT(k.box.x, 640) << "an RGB row came in";
  EXPECT_EQ(Cli({"annot", "convert", csv, dir_ + "/x.json", "--camera", "left"}, &out, &err), 3);
  EXPECT_NE(err.find("no boxes on camera 'left'"), std::string::npos) << err;
}

TEST_F(AnnotCli, ImageSizesComeFromTheOptionsOrTheSessionAndZeroIsNeverWritten) {
  std::string out, err;
  const std::string csv = dir_ + "/boxes3.csv";
  WriteTwoCameraBoxes(csv);
  // Without a size, the formats that store one refuse and say where it can come from.
  for (const std::string to : {"yolo", "coco", "cvat-video"}) {
    EXPECT_EQ(Cli({"annot", "convert", csv, dir_ + "/nosize_" + to, "--to", to, "--camera", "rgb"}, &out, &err), 2) << to;
    EXPECT_NE(err.find("give --width and --height, or --session"), std::string::npos) << err;
    EXPECT_FALSE(std::filesystem::exists(dir_ + "/nosize_" + to)) << to;
  }
  ASSERT_EQ(Cli({"annot", "convert", csv, dir_ + "/sized.json", "--to", "coco", "--camera", "rgb", "--width", "1440",
                 "--height", "1080"},
                &out, &err),
            0)
      << err;
  auto j = nlohmann::json::parse(ReadText(dir_ + "/sized.json"));
  ASSERT_EQ(j["images"].size(), 2u);
  for (const auto& im : j["images"]) {
    EXPECT_EQ(im["width"], 1440);
    EXPECT_EQ(im["height"], 1080);
  }
  EXPECT_EQ(Cli({"annot", "convert", csv, dir_ + "/half.json", "--to", "coco", "--width", "1440"}, &out, &err), 2);

  // A session: its rig's camera of the boxes written.
  Rig rig;
  rig.event_camera = CameraModel(640, 480, 500, 500, 320, 240);
  rig.rgb_camera = CameraModel(1440, 1080, 1200, 1200, 720, 540);
  ASSERT_TRUE(WriteRigJson(dir_ + "/rig.json", rig).ok());
  std::ofstream(dir_ + "/events.csv") << "x,y,p,t\n1,2,1,0\n3,4,0,100\n";
  SessionFile s;
  s.sources["events"] = "events.csv";
  s.rig = "rig.json";
  ASSERT_TRUE(WriteSessionFile(dir_ + "/session.saccade", s).ok());
  ASSERT_EQ(Cli({"annot", "convert", csv, dir_ + "/yolo", "--to", "yolo", "--camera", "event", "--session",
                 dir_ + "/session.saccade"},
                &out, &err),
            0)
      << err;
  auto frames = nlohmann::json::parse(ReadText(dir_ + "/yolo/frames.json"));
  EXPECT_EQ(frames["width"], 640);
  EXPECT_EQ(frames["height"], 480);
  // (100 + 20 / 2) / 640, (50 + 40 / 2) / 480, 20 / 640, 40 / 480
  const std::string first = ReadText(dir_ + "/yolo/obj_train_data/frame_000000.txt");
  EXPECT_EQ(first, "0 0.171875 0.14583333333333334 0.03125 0.08333333333333333\n") << first;
}

TEST_F(AnnotCli, BadInputIsReportedAndTheOutputLeftAlone) {
  std::string out, err;
  const std::string target = dir_ + "/keep.json";
  std::ofstream(target) << "precious\n";
  std::ofstream(dir_ + "/bad.xml") << "<annotations>\n<track id=\"1\" label=\"car\">\n<box frame=\"0\"/>\n</track>\n</annotations>\n";
  EXPECT_EQ(Cli({"annot", "convert", dir_ + "/bad.xml", target}, &out, &err), 3);
  EXPECT_NE(err.find("bad.xml:3: <box>: track 1, frame 0: 'xtl' is missing or not a number"), std::string::npos) << err;
  EXPECT_EQ(ReadText(target), "precious\n");
  EXPECT_EQ(Cli({"annot", "convert", src_, dir_ + "/x.txt"}, &out, &err), 2);
  EXPECT_NE(err.find("give --to"), std::string::npos);
  EXPECT_EQ(Cli({"annot", "convert", src_, dir_ + "/x", "--to", "pascal"}, &out, &err), 2);
  EXPECT_EQ(Cli({"annot", "stats", dir_ + "/missing.json"}, &out, &err), 3);
  EXPECT_NE(err.find("missing.json: cannot open"), std::string::npos) << err;
}

}  // namespace
}  // namespace saccade
