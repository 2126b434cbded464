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

namespace saccade::calib {
namespace {

// What MATLAB's jsonencode(toStruct(stereoParams)) writes for a rig, in MATLAB's
// conventions: IntrinsicMatrix = K', principal point + 1, row-vector rotation R',
// translation in millimetres. Extra fields MATLAB adds are ignored.
std::string MatlabJson(const std::string& intrinsic1, const std::string& extra = "") {
  return R"({"CameraParameters1": {"IntrinsicMatrix": )" + intrinsic1 +
         R"(, "RadialDistortion": [-0.12, 0.05], "TangentialDistortion": [0.0005, -0.0003],
             "ImageSize": [480, 640], "WorldUnits": "millimeters", "NumPatterns": 20},
           "CameraParameters2": {"IntrinsicMatrix": [[1253, 0, 0], [0, 1251.5, 0], [722.2, 539.4, 1]],
             "RadialDistortion": [-0.08, 0.02, 0.001], "TangentialDistortion": [0.0002, 0.0004],
             "ImageSize": [1080, 1440], "WorldUnits": "millimeters"},
           "RotationOfCamera2": [[0.9998, 0.0, -0.0199987], [0.0, 1.0, 0.0], [0.0199987, 0.0, 0.9998]],
           "TranslationOfCamera2": [-60, 2, 1])" + extra + "}";
}

TEST(RigFiles, MatlabStereoParametersImportWithMatlabsConventions) {
  const std::string dir = test::ScratchDir("");
  const std::string path = dir + "/stereoParams.json";
  test::WriteFile(path, MatlabJson("[[562, 0, 0], [0, 561.2, 0], [319.6, 242.3, 1]]"));
  const auto rig = ReadRigFile(path);
  ASSERT_TRUE(rig.ok()) << rig.status().message();
  EXPECT_EQ(rig->event_camera.width(), 640);
  EXPECT_EQ(rig->event_camera.height(), 480);
  EXPECT_DOUBLE_EQ(rig->event_camera.fx(), 562);
  EXPECT_DOUBLE_EQ(rig->event_camera.fy(), 561.2);
  EXPECT_NEAR(rig->event_camera.cx(), 318.6, 1e-12);  // MATLAB's pixel centres start at 1
  EXPECT_NEAR(rig->event_camera.cy(), 241.3, 1e-12);
  EXPECT_EQ(rig->event_camera.distortion_coeffs(), (std::vector<double>{-0.12, 0.05, 0.0005, -0.0003, 0.0}));
  EXPECT_DOUBLE_EQ(rig->rgb_camera.distortion_coeffs()[4], 0.001);
  EXPECT_EQ(rig->rgb_camera.width(), 1440);
  // x2 = x1 * R_matlab + t: OpenCV's R is the transpose, T in metres.
  EXPECT_NEAR(rig->rgb_from_event.rotation(0, 2), 0.0199987, 1e-12);
  EXPECT_NEAR(rig->rgb_from_event.rotation(2, 0), -0.0199987, 1e-12);
  EXPECT_NEAR(rig->rgb_from_event.translation.x(), -0.060, 1e-12);
  EXPECT_NEAR(rig->rgb_from_event.translation.y(), 0.002, 1e-12);
  // Converted to the other formats, it reads back the same.
  for (const char* name : {"rig.json", "rig.yml", "rig-camchain.yaml"}) {
    ASSERT_TRUE(WriteRigFile(dir + "/" + name, *rig).ok()) << name;
    const auto back = ReadRigFile(dir + "/" + name);
    ASSERT_TRUE(back.ok()) << name;
    EXPECT_NEAR(back->event_camera.cx(), 318.6, 1e-9) << name;
    EXPECT_NEAR(back->rgb_from_event.translation.x(), -0.060, 1e-12) << name;
  }
}

TEST(RigFiles, MatlabStereoParametersWithSkewOrMissingFieldsAreRefusedByName) {
  const std::string dir = test::ScratchDir("");
  const auto refused = [&](const std::string& text, const std::string& expect) {
    const std::string path = dir + "/m.json";
    test::WriteFile(path, text);
    const auto r = ReadRigFile(path);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find(expect), std::string::npos) << r.status().message();
  };
  refused(MatlabJson("[[562, 0, 0], [3.5, 561.2, 0], [319.6, 242.3, 1]]"), "skew");
  refused(MatlabJson("[[562, 0, 0], [0, 561.2, 0]]"), "CameraParameters1: IntrinsicMatrix must be a 3x3 matrix");
  refused(MatlabJson("[[562, 0, 0], [0, 561.2, 0], [319.6, \"a\", 1]]"), "holds something other than numbers");
  refused(R"({"CameraParameters1": {}, "CameraParameters2": {}})", "IntrinsicMatrix");
  std::string no_t = MatlabJson("[[562, 0, 0], [0, 561.2, 0], [319.6, 242.3, 1]]");
  no_t.replace(no_t.find("TranslationOfCamera2"), 20, "Translation_Of_Cam_2");
  refused(no_t, "TranslationOfCamera2");
}

}  // namespace
}  // namespace saccade::calib
