#include "engine/ttc/ettc.h"

#include <gtest/gtest.h>

#include <random>

#include "engine/core/event_span.h"
#include "tests/support/motion_generators.h"

namespace saccade::ttc {
namespace {

// Exact normal-flow rows of paper 000's model for parameters a.
std::vector<FlowRow> ExactRows(const Eigen::Vector3d& a, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<FlowRow> rows;
  for (int k = 0; k < n; ++k) {
    const double qx = 0.3 * U(rng), qy = 0.2 * U(rng), dt = 0.1 * U(rng);
    const double x = (qx + a.x() * dt) / (1 + a.z() * dt), y = (qy + a.y() * dt) / (1 + a.z() * dt);
    const double ux = (a.z() * x - a.x()) / (1 + a.z() * dt), uy = (a.z() * y - a.y()) / (1 + a.z() * dt);
    const double ang = M_PI * U(rng);
    const double cx = std::cos(ang), cy = std::sin(ang), un = ux * cx + uy * cy;
    if (std::fabs(un) < 1e-3) continue;
    rows.push_back({x, y, dt, un * cx, un * cy});
  }
  return rows;
}

TEST(EttcLinear, RecoversTheParametersExactlyOnNoiseFreeNormalFlow) {
  for (const Eigen::Vector3d& a : {Eigen::Vector3d(0.05, -0.02, 0.5), Eigen::Vector3d(-0.1, 0.04, 1.6),
                                  Eigen::Vector3d(0.0, 0.0, -0.3)}) {
    const LinearSolve s = SolveLinear(ExactRows(a, 500, 1));
    ASSERT_TRUE(s.ok);
    EXPECT_NEAR(s.a.x(), a.x(), 1e-9);
    EXPECT_NEAR(s.a.y(), a.y(), 1e-9);
    EXPECT_NEAR(s.a.z(), a.z(), 1e-9);
    EXPECT_EQ(s.inliers, s.rows);
  }
}

TEST(EttcLinear, SignConventionOfTheTimeTerm) {
  // The released code uses (t_k - t_ref) instead of dt = t_ref - t_k; with that
  // sign a_z comes out biased. Flipping dt in the rows must not reproduce a.
  const Eigen::Vector3d a(0.05, -0.02, 1.0);
  auto rows = ExactRows(a, 500, 2);
  for (auto& r : rows) r.dt = -r.dt;
  const LinearSolve s = SolveLinear(rows, 0);
  EXPECT_GT(std::fabs(s.a.z() - a.z()), 1e-3);
}

TEST(EttcLinear, RobustToGrossOutliers) {
  const Eigen::Vector3d a(0.03, 0.01, 0.7);
  auto rows = ExactRows(a, 800, 3);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  for (size_t k = 0; k < rows.size(); k += 5) {  // 20 % wrong flows
    rows[k].nx = 0.5 * U(rng);
    rows[k].ny = 0.5 * U(rng);
  }
  const LinearSolve s = SolveLinear(rows);
  ASSERT_TRUE(s.ok);
  EXPECT_NEAR(s.a.z(), 0.7, 0.01);
}

TEST(EttcLinear, TooFewRowsFail) {
  EXPECT_FALSE(SolveLinear(ExactRows({0, 0, 1}, 5, 5)).ok);
}

TEST(EttcRegistration, GradientMatchesFiniteDifferences) {
  test::LoomingScene sc;
  sc.a_z = 0.8;
  const motion::WindowEvents w = test::LoomingWindow(sc);
  const EttcEstimate est = EstimateEttc(w, sc.roi);
  ASSERT_GT(est.contour.size(), 100u);
  const repr::LinearTimeSurface lts = repr::BuildLinearTimeSurface(w, sc.roi);
  const Eigen::Vector3d a(0.01, -0.02, 0.6);
  Eigen::Vector3d g;
  RegistrationCost(lts, sc.frame, est.contour, a, 0.2, &g);
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d ap = a, am = a;
    ap[j] += 1e-7;
    am[j] -= 1e-7;
    const double fd = (RegistrationCost(lts, sc.frame, est.contour, ap, 0.2) -
                       RegistrationCost(lts, sc.frame, est.contour, am, 0.2)) / 2e-7;
    EXPECT_NEAR(g[j], fd, 1e-4 * g.norm()) << j;
  }
}

struct LoomCase {
  double a_x, a_y, a_z;
};

class EttcLooming : public ::testing::TestWithParam<LoomCase> {};

TEST_P(EttcLooming, FullEstimateRecoversTtc) {
  const LoomCase c = GetParam();
  test::LoomingScene sc;
  sc.a_x = c.a_x;
  sc.a_y = c.a_y;
  sc.a_z = c.a_z;
  const motion::WindowEvents w = test::LoomingWindow(sc);
  const EttcEstimate est = EstimateEttc(w, sc.roi);
  ASSERT_TRUE(est.linear_ok) << "points " << est.points << " flows " << est.flows;
  EXPECT_GT(est.flows, 400);
  EXPECT_NEAR(est.a_linear.z(), c.a_z, 0.02 * c.a_z);  // measured: at most 1.66 %
  // Registration converges from the linear start and does not lose accuracy.
  EXPECT_TRUE(est.registration.ok);
  EXPECT_LE(est.registration.cost, est.registration.start_cost);
  EXPECT_NEAR(est.a.z(), c.a_z, 0.015 * c.a_z);  // measured: at most 1.46 %; 1000 random contour points
  EXPECT_NEAR(est.a.x(), c.a_x, 0.05 * c.a_z + 0.01);
  EXPECT_NEAR(est.a.y(), c.a_y, 0.05 * c.a_z + 0.01);
}

INSTANTIATE_TEST_SUITE_P(Cases, EttcLooming,
                         ::testing::Values(LoomCase{0, 0, 0.5}, LoomCase{0.03, -0.02, 1.0}, LoomCase{-0.05, 0.0, 2.0}));

}  // namespace
}  // namespace saccade::ttc
