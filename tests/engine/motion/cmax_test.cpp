#include "engine/motion/cmax.h"

#include <gtest/gtest.h>

#include "tests/support/motion_generators.h"

namespace saccade::motion {
namespace {

const PixelFrame kFrame{300, 300, 160, 120};
const PixelRoi kRoi{10, 10, 310, 230};

struct Case {
  WarpKind kind;
  std::vector<double> truth;
};

// Each model recovers its own parameters from a start 20-25 % off, to within a
// tenth of a pixel of displacement over the window (the optimum of a bilinear IWE
// sits that close to the truth, not exactly on it: votes favour pixel centres).
TEST(Cmax, EachWarpModelRecoversItsParameters) {
  const std::vector<Case> cases = {
      {WarpKind::kTranslation, {0.15, -0.1}},
      {WarpKind::kRotation, {0.8}},
      {WarpKind::kAffine, {0.3, 0.05, -0.04, 0.25, 0.05, -0.03}},
      {WarpKind::kSimilarity, {0.06, -0.04, 0.3, 0.35}},
      {WarpKind::kTimeVariantAffine, {0.05, -0.03, 0.5}},
      {WarpKind::kScaling, {0.6}},
  };
  for (const auto& c : cases) {
    const WarpModel m{c.kind, 0.03, -0.02};
    const WindowEvents w = test::SpotWindow(m, c.truth.data(), kFrame, kRoi, 20000, 200, 0.2, 11);
    ContrastFunction fn(w, m, kRoi);
    std::vector<double> start(c.truth.size());
    for (size_t j = 0; j < start.size(); ++j) start[j] = c.truth[j] * (j % 2 ? 0.8 : 1.25);
    const CmaxResult r = MaximizeContrast(fn, start.data());
    const auto scale = ParameterPixelScale(w, m);
    for (size_t j = 0; j < c.truth.size(); ++j)
      EXPECT_NEAR(r.theta[j], c.truth[j], 0.1 / scale[j]) << WarpName(c.kind) << " param " << j;
    EXPECT_GT(r.contrast, r.start_contrast) << WarpName(c.kind);
  }
}

TEST(Cmax, CoarseGridFindsTheBasinFromZero) {
  const WarpModel m{WarpKind::kTimeVariantAffine};
  const double truth[3] = {0.02, 0.01, 0.8};
  const WindowEvents w = test::SpotWindow(m, truth, kFrame, kRoi, 20000, 60, 0.3, 12);
  ContrastFunction fn(w, m, kRoi);
  CmaxOptions opt;
  opt.grid = {{}, {}, {-1, -0.5, 0, 0.5, 1, 1.5, 2}};
  const double zero[3] = {0, 0, 0};
  const CmaxResult r = MaximizeContrast(fn, zero, opt);
  EXPECT_NEAR(r.theta[2], 0.8, 0.01);
  EXPECT_GT(r.evaluations, 7u);
}

TEST(Cmax, ParameterScaleIsPixelsPerUnit) {
  // Translation: dW/dv = dt, so the scale is f * 95th percentile of |dt|.
  const double th[2] = {0, 0};
  const WindowEvents w = test::SpotWindow({WarpKind::kTranslation}, th, kFrame, kRoi, 10000, 10, 0.2, 13);
  const auto s = ParameterPixelScale(w, {WarpKind::kTranslation});
  EXPECT_NEAR(s[0], 300 * 0.095, 0.5);
  EXPECT_NEAR(s[1], 300 * 0.095, 0.5);
}

}  // namespace
}  // namespace saccade::motion
