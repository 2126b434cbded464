// The method comparison table (methods x e_TTC x runtime) of a TTC run, as CSV
// or Markdown: what saccade-cli ttc --method all prints and the workstation exports.
#pragma once

#include <string>
#include <vector>

#include "engine/eval/ttc_metrics.h"
#include "engine/io/ttc_series.h"
#include "engine/ttc/ttc_runner.h"

namespace saccade::ttc {

struct AblationRow {
  std::string method;
  size_t estimates = 0, valid = 0;
  eval::TtcError error;          // NaN figures without ground truth
  eval::RuntimeStats runtime;
  // Why the invalid estimates are invalid: each reason with its count, most frequent first.
  std::vector<std::pair<std::string, size_t>> reasons;
};

AblationRow Summarize(const std::string& method, const std::vector<TtcEstimate>& estimates, const io::TtcSeries& gt);

std::string AblationCsv(const std::vector<AblationRow>& rows);
std::string AblationMarkdown(const std::vector<AblationRow>& rows);

}  // namespace saccade::ttc
