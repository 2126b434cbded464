// Damaged rig files (cases found by fuzz-rig): a clear error, never a crash or a
// multi-gigabyte allocation.
#include "calibration/rig_files.h"

#include <gtest/gtest.h>

#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade::calib {
namespace {

std::string Matrix(const std::string& name, const std::string& rows, const std::string& cols, const std::string& data) {
  return name + ": !!opencv-matrix\n   rows: " + rows + "\n   cols: " + cols + "\n   dt: d\n   data: [ " + data + " ]\n";
}

std::string StereoYaml(const std::string& m1_rows, const std::string& m1_data) {
  return "%YAML:1.0\n---\n" + Matrix("M1", m1_rows, "3", m1_data) + Matrix("D1", "1", "5", "0, 0, 0, 0, 0") +
         Matrix("M2", "3", "3", "900, 0, 720, 0, 900, 540, 0, 0, 1") + Matrix("D2", "1", "5", "0, 0, 0, 0, 0") +
         Matrix("R", "3", "3", "1, 0, 0, 0, 1, 0, 0, 0, 1") + Matrix("T", "3", "1", "-0.1, 0, 0");
}

TEST(RigFiles, OpenCvYamlReadsAndDeclaredSizesAreBoundedBeforeOpenCvAllocates) {
  const auto good = ReadRigFile(test::WriteScratchFile("good.yml", StereoYaml("3", "500, 0, 320, 0, 500, 240, 0, 0, 1")));
  ASSERT_TRUE(good.ok()) << good.status().message();
  EXPECT_DOUBLE_EQ(good->event_camera.fx(), 500);
  EXPECT_EQ(good->event_camera.width(), 641);  // no sizes in the file: twice the principal point, plus one
  EXPECT_DOUBLE_EQ(good->rgb_from_event.translation.x(), -0.1);

  const auto huge = ReadRigFile(test::WriteScratchFile("huge.yml", StereoYaml("2147483647", "1")));
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(huge.status().message().find("huge.yml: byte "), std::string::npos) << huge.status().message();
  EXPECT_NE(huge.status().message().find("rows must be a number from 0 to 16"), std::string::npos);

  const auto word = ReadRigFile(test::WriteScratchFile("word.yml", StereoYaml("cols: 3", "1")));
  ASSERT_FALSE(word.ok());
  EXPECT_NE(word.status().message().find("must be a number"), std::string::npos) << word.status().message();
}

TEST(RigFiles, OpenCvYamlWithWrongShapesOrBrokenSyntaxIsAnError) {
  const auto small = ReadRigFile(test::WriteScratchFile("small.yml", StereoYaml("2", "500, 0, 320, 0, 500, 240")));
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.status().message().find("M1, M2 and R must be 3x3"), std::string::npos) << small.status().message();

  const auto broken = ReadRigFile(test::WriteScratchFile("broken.yml", "%YAML:1.0\n---\nM1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1, 2\n"));
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("broken.yml"), std::string::npos) << broken.status().message();
}

TEST(RigFiles, KalibrCamchainWithWrongTypesIsAnError) {
  const auto bad = ReadRigFile(test::WriteScratchFile("bad_camchain.yaml", "cam0:\n  intrinsics: [a, b, c, d]\n  resolution: [640, 480]\n"));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("not a readable Kalibr camchain"), std::string::npos) << bad.status().message();
}

}  // namespace
}  // namespace saccade::calib
