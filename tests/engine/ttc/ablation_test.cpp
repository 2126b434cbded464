// The method table: every figure over the estimates compared with the ground truth,
// and the ones left out counted beside them, in the Markdown and the CSV alike.
#include "engine/ttc/ablation.h"

#include <gtest/gtest.h>

#include <limits>

namespace saccade::ttc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TtcEstimate At(int64_t t_us, double ttc_s, bool valid = true) {
  TtcEstimate e;
  e.t_us = t_us;
  e.ttc_s = ttc_s;
  e.valid = valid;
  if (!valid) e.reason = "CMax did not converge after 61 iterations";
  return e;
}

TEST(AblationTest, EstimatesLeftOutOfTheErrorAreCounted) {
  // Ground truth 2 s until 300 ms, then infinite (the target stopped closing).
  io::TtcSeries gt;
  gt.t_us = {0, 300000, 300001, 600000};
  gt.ttc_s = {2.0, 2.0, kInf, kInf};
  // 2.2 s (10 %), 1.9 s (5 %), no expansion (infinite), an invalid one without a value,
  // and one after the stop.
  const std::vector<TtcEstimate> est{At(100000, 2.2), At(150000, 1.9), At(200000, kInf), At(250000, kInf, false),
                                     At(400000, 3.0)};
  const AblationRow r = Summarize("cmax-affine", est, gt);
  EXPECT_EQ(r.estimates, 5u);
  EXPECT_EQ(r.valid, 4u);
  EXPECT_EQ(r.error.compared, 2u);
  EXPECT_EQ(r.error.unestimated, 2u);
  EXPECT_EQ(r.error.no_ground_truth, 1u);
  EXPECT_NEAR(r.error.mean_percent, 7.5, 1e-9);
  ASSERT_EQ(r.reasons.size(), 1u);
  EXPECT_EQ(r.reasons[0].second, 1u);
  const std::string md = AblationMarkdown({r});
  EXPECT_NE(md.find("compared (left out: no TTC / no GT)"), std::string::npos) << md;
  EXPECT_NE(md.find("| cmax-affine | 5 (4) | 2 (2 / 1) | 7.50 |"), std::string::npos) << md;
  const std::string csv = AblationCsv({r});
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "method,estimates,valid,compared,left_out_no_ttc,left_out_no_gt,e_ttc_percent,median_error_percent,"
            "p90_error_percent,median_runtime_ms,mean_runtime_ms,max_runtime_ms");
  EXPECT_EQ(csv.substr(csv.find('\n') + 1, 31), "cmax-affine,5,4,2,2,1,7.500,7.5");
}

}  // namespace
}  // namespace saccade::ttc
