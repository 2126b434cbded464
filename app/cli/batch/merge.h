// One table for a whole batch: a row per sequence (per method for ttc), the
// pooled figures over the dataset (e_TTC over every estimate, COCO AP over
// every image of every sequence, NOD / NOR summed), and the failed tasks.
// Written as RESULTS/merged.csv, merged.md and merged.json.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "app/cli/batch/plan.h"
#include "app/cli/batch/status.h"

namespace saccade::cli::batch {

struct MergedTable {
  std::vector<std::string> columns;       // sequence, method, then the figures
  std::vector<nlohmann::json> rows;       // objects keyed by column; null: no figure
  std::vector<nlohmann::json> pooled;     // the same columns, sequence = "(pooled)"
  std::vector<nlohmann::json> failed;     // {sequence, exit_code, reason}
  std::vector<std::string> pending;       // not run yet (or still running)
};

Result<MergedTable> MergeResults(const Plan& plan, const BatchView& view);

std::string MergedCsv(const MergedTable& t);
std::string MergedMarkdown(const Plan& plan, const MergedTable& t);
nlohmann::json MergedJson(const Plan& plan, const MergedTable& t);

// Writes the three files; returns their paths.
Result<std::vector<std::string>> WriteMerged(const Plan& plan, const MergedTable& t);

}  // namespace saccade::cli::batch
