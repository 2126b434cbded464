#include "engine/motion/contrast.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/motion_generators.h"

namespace saccade::motion {
namespace {

const PixelFrame kFrame{300, 300, 160, 120};
const PixelRoi kRoi{10, 10, 310, 230};

TEST(Contrast, ObjectiveNamesRoundTrip) {
  for (Objective o : {Objective::kVariance, Objective::kMeanSquare, Objective::kGradientMagnitude})
    EXPECT_EQ(ParseObjective(ObjectiveName(o)), o);
}

TEST(Contrast, BilinearVotesConserveMassAndVarianceIsExact) {
  // Two events at known sub-pixel positions, no blur: the IWE holds the bilinear
  // weights and the variance follows from them by hand.
  WindowEvents w;
  w.frame = {1, 1, 0, 0};
  w.push({2.25f, 3.5f}, 0.0f, 1);
  w.push({4.0f, 1.0f}, 0.0f, -1);
  ContrastOptions o;
  o.sigma_px = 0;
  ContrastFunction fn(w, {WarpKind::kTranslation}, {0, 0, 8, 6}, o);
  const double zero[2] = {0, 0};
  const cv::Mat I = fn.Iwe(zero);
  EXPECT_DOUBLE_EQ(I.at<double>(3, 2), 0.75 * 0.5);
  EXPECT_DOUBLE_EQ(I.at<double>(3, 3), 0.25 * 0.5);
  EXPECT_DOUBLE_EQ(I.at<double>(4, 2), 0.75 * 0.5);
  EXPECT_DOUBLE_EQ(I.at<double>(4, 3), 0.25 * 0.5);
  EXPECT_DOUBLE_EQ(I.at<double>(1, 4), 1.0);
  EXPECT_DOUBLE_EQ(cv::sum(I)[0], 2.0);
  const double n = 48, mean = 2.0 / n;
  const double sq = 2 * 0.375 * 0.375 + 2 * 0.125 * 0.125 + 1.0;
  EXPECT_NEAR(fn.Evaluate(zero), sq / n - mean * mean, 1e-15);
}

TEST(Contrast, BlurKeepsTheMassOfInteriorEvents) {
  const double th[3] = {0.1, -0.05, 0.4};
  const WindowEvents w = test::SpotWindow({WarpKind::kTimeVariantAffine}, th, kFrame, kRoi, 3000, 20, 0.2, 3);
  ContrastFunction fn(w, {WarpKind::kTimeVariantAffine}, kRoi);
  EXPECT_NEAR(cv::sum(fn.Iwe(th))[0], 3000.0, 1e-6);
}

TEST(Contrast, SinglePrecisionGivesTheDoubleValues) {
  const double th[3] = {0.1, -0.05, 0.4};
  const WindowEvents w = test::SpotWindow({WarpKind::kTimeVariantAffine}, th, kFrame, kRoi, 3000, 20, 0.2, 3);
  for (Objective o : {Objective::kVariance, Objective::kMeanSquare, Objective::kGradientMagnitude}) {
    ContrastOptions opt;
    opt.objective = o;
    ContrastFunction d(w, {WarpKind::kTimeVariantAffine}, kRoi, opt);
    opt.single_precision = true;
    ContrastFunction f(w, {WarpKind::kTimeVariantAffine}, kRoi, opt);
    for (double scale : {0.0, 0.5, 1.0}) {
      const double t[3] = {th[0] * scale, th[1] * scale, th[2] * scale};
      const double vd = d.Evaluate(t), vf = f.Evaluate(t);
      EXPECT_GT(vd, 0) << ObjectiveName(o);
      EXPECT_NEAR(vf / vd, 1.0, 1e-5) << ObjectiveName(o) << " at " << scale;
    }
    const cv::Mat iwe = f.Iwe(th);
    EXPECT_EQ(iwe.type(), CV_64F);
    EXPECT_NEAR(cv::norm(iwe, d.Iwe(th), cv::NORM_INF), 0.0, 1e-5);
  }
}

TEST(Contrast, TrueWarpMaximisesEveryObjective) {
  const double th[3] = {0.1, -0.05, 0.4};
  const WindowEvents w = test::SpotWindow({WarpKind::kTimeVariantAffine}, th, kFrame, kRoi, 5000, 30, 0.2, 4);
  for (Objective o : {Objective::kVariance, Objective::kMeanSquare, Objective::kGradientMagnitude}) {
    ContrastOptions opt;
    opt.objective = o;
    opt.normalized = true;
    ContrastFunction fn(w, {WarpKind::kTimeVariantAffine}, kRoi, opt);
    const double best = fn.Evaluate(th);
    EXPECT_GT(best, 1.5) << ObjectiveName(o);  // sharper than the unwarped events
    for (int j = 0; j < 3; ++j) {
      double t2[3] = {th[0], th[1], th[2]};
      t2[j] += 0.05;
      EXPECT_LT(fn.Evaluate(t2), best) << ObjectiveName(o) << " param " << j;
    }
  }
}

// Relative error of the analytic gradient against central differences, at a point
// away from the optimum (where the gradient is large).
double GradientError(WarpKind kind, Objective o, bool normalized) {
  const WarpModel m{kind, 0.02, -0.01};
  const double truth[6] = {0.08, -0.05, 0.3, 0.1, -0.06, 0.04};
  const WindowEvents w = test::SpotWindow(m, truth, kFrame, kRoi, 4000, 25, 0.2, 5);
  ContrastOptions opt;
  opt.objective = o;
  opt.normalized = normalized;
  ContrastFunction fn(w, m, kRoi, opt);
  const int P = m.num_params();
  double th[6];
  for (int j = 0; j < 6; ++j) th[j] = truth[j] * 0.7 + 0.01;
  double g[6];
  fn.Evaluate(th, g);
  double num = 0, den = 0;
  for (int j = 0; j < P; ++j) {
    const double h = 1e-7;
    double tp[6], tm[6];
    std::copy(th, th + 6, tp);
    std::copy(th, th + 6, tm);
    tp[j] += h;
    tm[j] -= h;
    const double fd = (fn.Evaluate(tp) - fn.Evaluate(tm)) / (2 * h);
    num += (fd - g[j]) * (fd - g[j]);
    den += g[j] * g[j];
  }
  return std::sqrt(num / den);
}

TEST(Contrast, AnalyticGradientMatchesFiniteDifferences) {
  for (WarpKind k : {WarpKind::kTranslation, WarpKind::kRotation, WarpKind::kAffine, WarpKind::kSimilarity,
                     WarpKind::kTimeVariantAffine, WarpKind::kScaling})
    for (Objective o : {Objective::kVariance, Objective::kMeanSquare, Objective::kGradientMagnitude})
      for (bool normalized : {false, true})
        EXPECT_LT(GradientError(k, o, normalized), 1e-6)
            << WarpName(k) << " " << ObjectiveName(o) << (normalized ? " normalised" : "");
}

TEST(Contrast, EventsOutsideTheRoiDoNotVote) {
  WindowEvents w;
  w.frame = {1, 1, 0, 0};
  w.push({50.0f, 50.0f}, 0.0f, 1);
  w.push({-3.0f, 2.0f}, 0.0f, 1);
  ContrastFunction fn(w, {WarpKind::kTranslation}, {0, 0, 8, 6});
  const double zero[2] = {0, 0};
  EXPECT_EQ(cv::sum(fn.Iwe(zero))[0], 0.0);
  double g[2];
  EXPECT_EQ(fn.Evaluate(zero, g), 0.0);
  EXPECT_EQ(g[0], 0.0);
}

}  // namespace
}  // namespace saccade::motion
