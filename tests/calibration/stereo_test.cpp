// Stereo calibration on OpenCV's own stereo samples (13 pairs, 9x6, square 1),
// against the figures OpenCV 4.6's samples give on them (see the reference notes).
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "calibration/calibrate.h"
#include "calibration/rig_files.h"
#include "tests/support/test_data.h"

namespace saccade::calib {
namespace {

std::vector<std::string> Images(const char* side) {
  std::vector<std::string> p;
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char name[32];
    std::snprintf(name, sizeof(name), "opencv_stereo/%s%02d.jpg", side, i);
    p.push_back(test::RealData(name));
  }
  return p;
}

const CheckerboardOptions& Board() {
  static const CheckerboardOptions b = *CheckerboardOptions::Parse("9x6", 1.0);
  return b;
}

struct Views {
  std::vector<CornerView> left, right;
};

const Views& Detected(Detector d) {
  static std::map<Detector, Views> cache;
  auto it = cache.find(d);
  if (it == cache.end()) {
    Views v{*DetectCornersInFiles(Images("left"), Board(), d), *DetectCornersInFiles(Images("right"), Board(), d)};
    it = cache.emplace(d, std::move(v)).first;
  }
  return it->second;
}

TEST(StereoCalibration, ClassicDetectorReproducesOpenCvsSamples) {
  const Views& v = Detected(Detector::kClassic);
  const auto s = CalibrateStereo(v.left, v.right, Board());
  ASSERT_TRUE(s.ok()) << s.status().message();
  // calibrateCamera with default flags on classic corners + cornerSubPix 11x11: 0.407942 / 0.457764.
  EXPECT_NEAR(s->first.rms_px, 0.407942, 1e-3);
  EXPECT_NEAR(s->second.rms_px, 0.457764, 1e-3);
  EXPECT_NEAR(s->first.camera.fx(), 536.065, 0.05);
  EXPECT_NEAR(s->first.camera.cy(), 235.532, 0.05);
  // Pair 02 is the outlier (about 1.2 px per view in both cameras).
  EXPECT_NEAR(s->first.per_view_rms_px[1], 1.221, 0.01);
  EXPECT_NEAR(s->second.per_view_rms_px[1], 1.203, 0.03);
  EXPECT_EQ(s->outlier_views, std::vector<std::string>{"left02.jpg"});
  EXPECT_EQ(s->first.outlier_views.front(), "left02.jpg");
  // stereoCalibrate FIX_INTRINSIC, the start: 0.446931 (T = [-3.344, 0.042, 0.053] squares).
  EXPECT_NEAR(s->opencv_rms_px, 0.446931, 1e-3);
  // The joint refinement frees the intrinsics and weights each view by the inverse
  // of its RMS: the 1.2 px pair counts about a third of the others, so the pooled
  // (unweighted) RMS ends a little above the start's (0.4483 against 0.4469; with
  // equal weights it was 0.4444), the baseline within 0.4 % of OpenCV's.
  ASSERT_TRUE(s->joint_refined);
  EXPECT_NEAR(s->rms_px, 0.44829, 1e-3);
  EXPECT_NEAR(s->second_from_first.translation.x(), -3.3297, 2e-3);
  EXPECT_NEAR(s->second_from_first.translation.y(), 0.0361, 2e-3);
  EXPECT_NEAR(s->second_from_first.translation.z(), -0.0057, 2e-3);
  EXPECT_NE(s->first_camera.fx(), s->first.camera.fx());  // refined, while the mono result stays OpenCV's
  EXPECT_EQ(s->outlier_views, std::vector<std::string>{"left02.jpg"});  // still, with the refined figures
  EXPECT_EQ(s->pairs.size(), 13u);
}

TEST(StereoCalibration, SectorBasedDetectorUsesEveryPairAndBeatsTheTargets) {
  const Views& v = Detected(Detector::kSectorBased);
  for (const auto* side : {&v.left, &v.right})
    for (const auto& c : *side) EXPECT_TRUE(c.found) << c.name;  // right09 needs the flag fallback
  const auto s = CalibrateStereo(v.left, v.right, Board());
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_LE(s->first.rms_px, 0.26);
  EXPECT_LE(s->second.rms_px, 0.26);
  EXPECT_LE(s->rms_px, 0.28);
  // The sector-based corners refined by cornerSubPix (0.2564 / 0.2494 / 0.2709 with
  // the detector's own accuracy pass instead).
  EXPECT_NEAR(s->first.rms_px, 0.1781, 2e-3);
  EXPECT_NEAR(s->second.rms_px, 0.1835, 2e-3);
  EXPECT_NEAR(s->rms_px, 0.1958, 2e-3);
  EXPECT_EQ(s->pairs.size(), 13u);
  EXPECT_TRUE(s->outlier_views.empty());
  EXPECT_NEAR(s->second_from_first.translation.norm(), 3.318, 0.01);
  for (double e : s->per_view_rms_px) EXPECT_LT(e, 0.4);
  EXPECT_GT(s->epipolar_px, 0.0);
  EXPECT_LT(s->epipolar_px, 0.2);
  EXPECT_EQ(s->first.intrinsics_std.size(), 18u);  // OpenCV's fx..tau order
  EXPECT_LT(s->first.intrinsics_std[0], 2.0);      // fx known to a few pixels
  // The joint refinement's uncertainties: positive, and small for 13 pairs of sub-pixel corners.
  ASSERT_TRUE(s->joint_refined);
  EXPECT_LT(s->rms_px, s->opencv_rms_px + 1e-9);
  for (const auto* sd : {&s->first_std, &s->second_std}) {
    EXPECT_GT((*sd)[0], 0.0);
    EXPECT_LT((*sd)[0], 2.0);  // fx, px
    EXPECT_GT((*sd)[2], 0.0);
    EXPECT_LT((*sd)[2], 2.0);  // cx, px
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(s->rotation_std_deg[k], 0.0);
    EXPECT_LT(s->rotation_std_deg[k], 0.2);
    EXPECT_GT(s->translation_std[k], 0.0);
    EXPECT_LT(s->translation_std[k], 0.05);  // squares
  }
}

TEST(StereoCalibration, RigFilesRoundTripInEveryFormat) {
  const Views& v = Detected(Detector::kSectorBased);
  const auto s = CalibrateStereo(v.left, v.right, Board());
  ASSERT_TRUE(s.ok());
  Rig rig;
  rig.event_camera = s->first.camera;
  rig.rgb_camera = s->second.camera;
  rig.rgb_from_event = s->second_from_first;
  const std::string dir = test::ScratchDir("");
  // The left camera's k3 (0.07 here) is more than Kalibr's four-coefficient radtan can
  // stand in for: the export is refused, saying by how much and what to do.
  ASSERT_GT(std::abs(rig.event_camera.distortion_coeffs()[4]), 0.01);
  std::vector<std::string> notes;
  const Status kalibr = WriteRigFile(dir + "/k3_camchain.yaml", rig, &notes);
  ASSERT_FALSE(kalibr.ok());
  EXPECT_NE(kalibr.message().find("has no k3"), std::string::npos) << kalibr.message();
  EXPECT_NE(kalibr.message().find("--fix-k3"), std::string::npos) << kalibr.message();
  EXPECT_FALSE(std::filesystem::exists(dir + "/k3_camchain.yaml"));
  const auto fits = FitRigToFormat(rig, RigFormat::kKalibrCamchain);
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_TRUE(fits[0].refitted);
  EXPECT_GT(fits[0].max_px, kMaxFormatRefitPx);
  // Calibrated for the format (k3 held at zero), the rig is written as it is.
  MonoOptions fix;
  fix.fix_k3 = true;
  const auto s4 = CalibrateStereo(v.left, v.right, Board(), fix);
  ASSERT_TRUE(s4.ok());
  Rig rig4 = rig;
  rig4.event_camera = s4->first_camera;
  rig4.rgb_camera = s4->second_camera;
  rig4.rgb_from_event = s4->second_from_first;
  ASSERT_TRUE(WriteRigFile(dir + "/k4_camchain.yaml", rig4, &notes).ok());
  EXPECT_TRUE(notes.empty());
  const auto back4 = ReadRigFile(dir + "/k4_camchain.yaml");
  ASSERT_TRUE(back4.ok());
  for (size_t i = 0; i < 5; ++i)
    EXPECT_NEAR(back4->event_camera.distortion_coeffs()[i], rig4.event_camera.distortion_coeffs()[i], 1e-12) << i;
  // A small k3 is refitted, and the note says how far the fitted model is.
  Rig small = rig4;
  auto d = small.event_camera.distortion_coeffs();
  d[4] = 0.002;
  small.event_camera = CameraModel(small.event_camera.width(), small.event_camera.height(), small.event_camera.fx(),
                                   small.event_camera.fy(), small.event_camera.cx(), small.event_camera.cy(),
                                   DistortionModel::kRadTan, d);
  ASSERT_TRUE(WriteRigFile(dir + "/small_camchain.yaml", small, &notes).ok());
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("refitted to k1 k2 p1 p2"), std::string::npos) << notes[0];
  const auto fit_small = FitRigToFormat(small, RigFormat::kKalibrCamchain);
  EXPECT_LT(fit_small[0].max_px, kMaxFormatRefitPx);
  EXPECT_GT(fit_small[0].max_px, 0.0);
  const auto back_small = ReadRigFile(dir + "/small_camchain.yaml");
  ASSERT_TRUE(back_small.ok());
  EXPECT_NEAR(back_small->event_camera.distortion_coeffs()[0], fit_small[0].fitted.distortion_coeffs()[0], 1e-12);
  for (const std::string name : {"rig.json", "rig.yml"}) {
    const std::string path = dir + "/" + name;
    ASSERT_TRUE(WriteRigFile(path, rig).ok()) << name;
    const auto back = ReadRigFile(path);
    ASSERT_TRUE(back.ok()) << name << ": " << back.status().message();
    EXPECT_NEAR(back->event_camera.fx(), rig.event_camera.fx(), 1e-9) << name;
    EXPECT_NEAR(back->rgb_camera.cy(), rig.rgb_camera.cy(), 1e-9) << name;
    EXPECT_NEAR(back->event_camera.distortion_coeffs()[0], rig.event_camera.distortion_coeffs()[0], 1e-12) << name;
    EXPECT_TRUE(back->rgb_from_event.rotation.isApprox(rig.rgb_from_event.rotation, 1e-12)) << name;
    EXPECT_TRUE(back->rgb_from_event.translation.isApprox(rig.rgb_from_event.translation, 1e-12)) << name;
    EXPECT_EQ(back->event_camera.width(), 640) << name;
  }
  EXPECT_FALSE(RigFormatOf(dir + "/rig.txt").ok());
}

TEST(StereoCalibration, BadInputNamesTheViewsAndWhatToDo) {
  // A 7x5 board on 9x6 images: no view shows it.
  const auto board = *CheckerboardOptions::Parse("7x5", 1.0);
  std::vector<CornerView> views;
  for (const auto& p : Images("left")) {
    if (views.size() == 4) break;
    views.push_back(DetectCorners(cv::imread(p, cv::IMREAD_GRAYSCALE), board, Detector::kClassic, p.substr(p.rfind('/') + 1)));
  }
  std::vector<std::string> skipped;
  const auto r = CalibrateMono(views, board, {}, &skipped);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("only 0 of 4 views"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("left01.jpg"), std::string::npos);
  EXPECT_NE(r.status().message().find("board size"), std::string::npos);
  EXPECT_EQ(skipped.size(), 4u);
  // Unequal pair counts.
  const Views& v = Detected(Detector::kClassic);
  std::vector<CornerView> fewer(v.right.begin(), v.right.end() - 1);
  EXPECT_FALSE(CalibrateStereo(v.left, fewer, Board()).ok());
  // An unreadable image.
  EXPECT_FALSE(DetectCornersInFiles({test::RealData("opencv_stereo/stereo_calib.xml")}, Board(), Detector::kAuto).ok());
}

TEST(StereoCalibration, OutlierRuleNeedsAClearMargin) {
  EXPECT_EQ(OutlierViews({"a", "b", "c", "d"}, {0.2, 0.21, 0.19, 1.2}), std::vector<std::string>{"d"});
  EXPECT_TRUE(OutlierViews({"a", "b", "c", "d"}, {0.2, 0.21, 0.19, 0.35}).empty());  // below 0.5 px
  EXPECT_TRUE(OutlierViews({"a", "b"}, {0.2, 3.0}).empty());                         // too few views to judge
}

}  // namespace
}  // namespace saccade::calib
