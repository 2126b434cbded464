// The joint stereo refinement on corners projected through a known rig: from a
// perturbed start it recovers the rig, and with a few views ten times noisier
// than the rest, weighting the views by their accuracy gives those views little
// weight and a rotation closer to the truth than equal weights do.
#include "calibration/joint_refine.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace saccade::calib {
namespace {

struct Scene {
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> p1, p2;
  cv::Mat K1, D1, K2, D2, R, T;
};

// 16 board poses 0.45-0.9 m away, tilted up to about 35 degrees; corners seen by
// both cameras with Gaussian noise, sigma `noisy_px` in the first camera's views
// listed, else `px`.
Scene MakeScene(double px, double noisy_px, const std::vector<int>& noisy, uint64_t seed) {
  Scene s;
  s.K1 = (cv::Mat_<double>(3, 3) << 562, 0, 318.6, 0, 561.2, 241.3, 0, 0, 1);
  s.D1 = (cv::Mat_<double>(1, 5) << -0.12, 0.05, 0.0005, -0.0003, 0);
  s.K2 = (cv::Mat_<double>(3, 3) << 1253, 0, 721.2, 0, 1251.5, 538.4, 0, 0, 1);
  s.D2 = (cv::Mat_<double>(1, 5) << -0.08, 0.02, 0.0002, 0.0004, 0);
  cv::Rodrigues(cv::Vec3d(0.007, 0.014, 0.0), s.R);
  s.T = (cv::Mat_<double>(3, 1) << -0.06, 0.002, 0.001);
  std::vector<cv::Point3f> board;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 9; ++i) board.emplace_back(0.03f * static_cast<float>(i), 0.03f * static_cast<float>(j), 0.f);
  cv::RNG rng(seed);
  // The noise drawn in a fixed order (x, then y), the same under every compiler.
  const auto add_noise = [&](std::vector<cv::Point2f>* pts, double sigma) {
    for (auto& p : *pts) {
      const double dx = rng.gaussian(sigma);
      const double dy = rng.gaussian(sigma);
      p += cv::Point2f(static_cast<float>(dx), static_cast<float>(dy));
    }
  };
  for (int v = 0; v < 16; ++v) {
    const double a = 0.6 * std::sin(1.7 * v), b = 0.55 * std::cos(2.3 * v), c = 0.3 * std::sin(0.9 * v);
    const cv::Vec3d rv(a, b, c), tv(-0.12 + 0.03 * std::sin(v), -0.075 + 0.03 * std::cos(1.3 * v), 0.45 + 0.03 * v);
    cv::Mat R1;
    cv::Rodrigues(rv, R1);
    cv::Vec3d rv2;
    cv::Rodrigues(s.R * R1, rv2);
    const cv::Mat t2 = s.R * cv::Mat(tv) + s.T;
    std::vector<cv::Point2f> a1, a2;
    cv::projectPoints(board, rv, tv, s.K1, s.D1, a1);
    cv::projectPoints(board, rv2, cv::Vec3d(t2.at<double>(0), t2.at<double>(1), t2.at<double>(2)), s.K2, s.D2, a2);
    add_noise(&a1, std::find(noisy.begin(), noisy.end(), v) != noisy.end() ? noisy_px : px);
    add_noise(&a2, px);
    s.objects.push_back(board);
    s.p1.push_back(a1);
    s.p2.push_back(a2);
  }
  return s;
}

double RotationErrorDeg(const cv::Mat& R, const cv::Mat& truth) {
  cv::Mat d = R * truth.t(), rv;
  cv::Rodrigues(d, rv);
  return cv::norm(rv) * 180.0 / M_PI;
}

Result<JointRefineResult> Refine(const Scene& s, bool weight_views) {
  // The start: both cameras 0.5 % off in focal length and 2 px in the principal point,
  // the extrinsic rotation 0.2 degrees off, each pose from the first camera's corners.
  cv::Mat K1 = s.K1.clone(), K2 = s.K2.clone(), R;
  K1.at<double>(0, 0) *= 1.005, K1.at<double>(1, 1) *= 1.005, K1.at<double>(0, 2) += 2;
  K2.at<double>(0, 0) *= 0.995, K2.at<double>(1, 1) *= 0.995, K2.at<double>(1, 2) -= 2;
  cv::Mat dR;
  cv::Rodrigues(cv::Vec3d(0.0, 0.0035, 0.0), dR);
  R = dR * s.R;
  std::vector<cv::Vec3d> rv(s.objects.size()), tv(s.objects.size());
  for (size_t i = 0; i < s.objects.size(); ++i) cv::solvePnP(s.objects[i], s.p1[i], K1, s.D1, rv[i], tv[i]);
  JointRefineOptions o;
  o.weight_views = weight_views;
  return RefineStereoJoint(s.objects, s.p1, s.p2, K1, s.D1, K2, s.D2, R, s.T, rv, tv, o);
}

TEST(JointRefine, RecoversTheRigFromAPerturbedStart) {
  const Scene s = MakeScene(0.05, 0.05, {}, 1);
  const auto r = Refine(s, true);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_LT(r->rms_px, 0.075);  // the noise: 0.05 px per axis, 0.071 px per corner
  EXPECT_LT(r->rms_px, r->start_rms_px);
  ASSERT_TRUE(r->covariance_ok);
  // Within four of its own standard deviations of the truth.
  EXPECT_NEAR(r->K1.at<double>(0, 0), 562, 4 * r->first_std[0] + 1e-3);
  EXPECT_NEAR(r->K1.at<double>(0, 2), 318.6, 4 * r->first_std[2] + 1e-3);
  EXPECT_NEAR(r->K2.at<double>(1, 1), 1251.5, 4 * r->second_std[1] + 1e-3);
  const double rot_sd = std::hypot(r->rotation_std_deg[0], r->rotation_std_deg[1], r->rotation_std_deg[2]);
  EXPECT_LT(RotationErrorDeg(r->R, s.R), std::max(4 * rot_sd, 1e-3));
  EXPECT_LT(RotationErrorDeg(r->R, s.R), 0.1);  // from 0.2 degrees
  EXPECT_LT(r->first_std[2], 1.0);
  // Equal noise everywhere: the weights stay near one.
  ASSERT_EQ(r->first_view_weights.size(), s.objects.size());
  for (double w : r->first_view_weights) EXPECT_NEAR(w, 1.0, 0.25);
}

TEST(JointRefine, ViewWeightsDiscountNoisyViews) {
  // Three views ten times noisier in the first camera, over four noise draws: the
  // weights single them out every time, and on average the weighted fit's rotation
  // and principal point are nearer the truth.
  const std::vector<int> noisy = {2, 7, 11};
  double rot_w = 0, rot_e = 0, cx_w = 0, cx_e = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const Scene s = MakeScene(0.05, 0.5, noisy, seed);
    const auto weighted = Refine(s, true);
    const auto equal = Refine(s, false);
    ASSERT_TRUE(weighted.ok()) << weighted.status().message();
    ASSERT_TRUE(equal.ok()) << equal.status().message();
    EXPECT_TRUE(equal->first_view_weights.empty());
    ASSERT_EQ(weighted->first_view_weights.size(), s.objects.size());
    for (size_t i = 0; i < s.objects.size(); ++i) {
      const bool is_noisy = std::find(noisy.begin(), noisy.end(), static_cast<int>(i)) != noisy.end();
      // The pooled RMS over a view's own: about 0.25 / 0.7 for the noisy ones, 0.25 / 0.07 for the rest.
      if (is_noisy) EXPECT_LT(weighted->first_view_weights[i], 0.6) << "seed " << seed << " view " << i;
      else EXPECT_GT(weighted->first_view_weights[i], 2.0) << "seed " << seed << " view " << i;
    }
    rot_w += RotationErrorDeg(weighted->R, s.R) / 4, rot_e += RotationErrorDeg(equal->R, s.R) / 4;
    cx_w += std::fabs(weighted->K1.at<double>(0, 2) - 318.6) / 4;
    cx_e += std::fabs(equal->K1.at<double>(0, 2) - 318.6) / 4;
  }
  EXPECT_LT(rot_w, rot_e) << "mean rotation error: weighted " << rot_w << " deg, equal " << rot_e << " deg";
  EXPECT_LT(cx_w, cx_e) << "mean cx error: weighted " << cx_w << " px, equal " << cx_e << " px";
}

}  // namespace
}  // namespace saccade::calib
