// Divergence benchmarks' protocol: one estimate per consecutive batch of fixed
// duration (e.g. 0.5 s), scored against the ground-truth divergence of the batch.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/io/ttc_series.h"
#include "engine/ttc/ttc_runner.h"

namespace saccade::ttc {

// Ground-truth divergence (1/s, a_z = v / Z): per interval (gt/divergence.csv:
// t0_us,t1_us,divergence_per_s), or else from a TTC series (1 / TTC).
struct DivergenceTruth {
  std::vector<int64_t> t0_us, t1_us;
  std::vector<double> divergence;
  io::TtcSeries ttc;

  bool empty() const { return divergence.empty() && ttc.t_us.empty(); }
  // The interval's value for a batch: the interval holding the batch's midpoint;
  // without intervals, 1 / TTC at the midpoint. NaN where unknown.
  double at(int64_t t0_us, int64_t t1_us) const;
};

// Reads t0_us,t1_us,divergence_per_s (columns found by name); errors name the line.
Result<DivergenceTruth> ReadDivergenceCsv(const std::string& path);

struct DivergenceBatch {
  int64_t t0_us = 0, t1_us = 0;
  TtcEstimate estimate;   // valid, reason, a (a_z: the divergence), ttc_s, n_events, runtime_ms
  std::string reason;     // why there is no estimate (also when the batch could not be estimated at all)
  double gt_divergence = std::numeric_limits<double>::quiet_NaN();
  double error_percent = std::numeric_limits<double>::quiet_NaN();  // 100 |D - D_gt| / |D_gt|
};

struct DivergenceBatches {
  std::vector<DivergenceBatch> batches;
  double valid_fraction = 0;
  size_t scored = 0;  // valid batches with a ground truth
  double median_error_percent = std::numeric_limits<double>::quiet_NaN();
  double max_error_percent = std::numeric_limits<double>::quiet_NaN();
};

// The method comparison of a batch run: per method, batches, valid share, median and
// worst divergence error (%), median runtime (ms); Markdown or CSV.
std::string BatchesMarkdown(const std::vector<std::pair<std::string, DivergenceBatches>>& runs);
std::string BatchesCsv(const std::vector<std::pair<std::string, DivergenceBatches>>& runs);

// One runner.Single() per batch [t, t + batch_us) for t = from_us, from_us + batch_us,
// ... while the batch ends by to_us.
Result<DivergenceBatches> RunBatches(TtcRunner* runner, int64_t from_us, int64_t to_us, int64_t batch_us,
                                     const DivergenceTruth& truth, const Progress& progress = Progress());

}  // namespace saccade::ttc
