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
