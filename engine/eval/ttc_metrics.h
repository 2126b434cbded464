// Accuracy and timing figures of TTC estimates, as paper 000 (e_TTC, its
// metricRee) and paper 002 (runtime min / avg / max / total) report them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace saccade::eval {

// Linear interpolation of (t, value) samples sorted by t; NaN outside their span.
// An infinite neighbour makes the result infinite.
double Interpolate(const std::vector<int64_t>& t_us, const std::vector<double>& values, int64_t t);

struct TtcError {
  size_t estimates = 0;   // estimates given
  size_t compared = 0;    // those with a finite estimate and a finite, positive ground truth
  size_t unestimated = 0; // finite ground truth but no finite estimate (left out of the figures)
  size_t no_ground_truth = 0;  // at a time without a finite, positive ground truth (left out too)
  double mean_percent = 0, median_percent = 0, p90_percent = 0;  // of 100 |tau_hat - tau| / tau
};

TtcError TtcErrorOf(const std::vector<int64_t>& est_t_us, const std::vector<double>& est_ttc_s,
                    const std::vector<int64_t>& gt_t_us, const std::vector<double>& gt_ttc_s);

struct RuntimeStats {
  size_t count = 0;
  double min_ms = 0, mean_ms = 0, median_ms = 0, max_ms = 0, total_ms = 0;
};
RuntimeStats RuntimeStatsOf(std::vector<double> runtimes_ms);

// Percentile q in [0, 1] by linear interpolation between order statistics; NaN when empty.
double Percentile(std::vector<double> values, double q);

}  // namespace saccade::eval
