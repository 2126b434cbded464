#include "engine/ttc/ttc_batches.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/eval/ttc_metrics.h"
#include "engine/io/csv_table.h"

namespace saccade::ttc {

double DivergenceTruth::at(int64_t t0, int64_t t1) const {
  const int64_t mid = t0 + (t1 - t0) / 2;
  for (size_t k = 0; k < divergence.size(); ++k)
    if (t0_us[k] <= mid && mid < t1_us[k]) return divergence[k];
  if (!divergence.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double tau = eval::Interpolate(ttc.t_us, ttc.ttc_s, mid);
  if (std::isnan(tau)) return tau;
  return std::isinf(tau) ? 0.0 : 1.0 / tau;
}

Result<DivergenceTruth> ReadDivergenceCsv(const std::string& path) {
  auto table = io::CsvTable::Read(path);
  if (!table.ok()) return table.status();
  auto c0 = table->require({"t0_us"});
  if (!c0.ok()) return c0.status();
  auto c1 = table->require({"t1_us"});
  if (!c1.ok()) return c1.status();
  auto cd = table->require({"divergence_per_s", "divergence"});
  if (!cd.ok()) return cd.status();
  DivergenceTruth t;
  for (size_t r = 0; r < table->rows(); ++r) {
    auto a = table->number(r, *c0), b = table->number(r, *c1), d = table->number(r, *cd);
    if (!a.ok()) return a.status();
    if (!b.ok()) return b.status();
    if (!d.ok()) return d.status();
    if (!(*b > *a))
      return Status::InvalidArgument(path + ": line " + std::to_string(table->line(r)) + ": t1_us must be after t0_us");
    t.t0_us.push_back(std::llround(*a));
    t.t1_us.push_back(std::llround(*b));
    t.divergence.push_back(*d);
  }
  return t;
}

namespace {

struct BatchesRow {
  std::string method, valid, median, worst, runtime;
  size_t batches = 0;
};

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof(b), "%.*f", digits, v);
  return b;
}

std::vector<BatchesRow> Rows(const std::vector<std::pair<std::string, DivergenceBatches>>& runs) {
  std::vector<BatchesRow> rows;
  for (const auto& [method, r] : runs) {
    std::vector<double> rt;
    for (const auto& b : r.batches) rt.push_back(b.estimate.runtime_ms);
    rows.push_back({method, Fixed(100 * r.valid_fraction, 0) + " %", Fixed(r.median_error_percent, 2),
                    Fixed(r.max_error_percent, 2), Fixed(eval::Percentile(rt, 0.5), 0), r.batches.size()});
  }
  return rows;
}

}  // namespace

std::string BatchesMarkdown(const std::vector<std::pair<std::string, DivergenceBatches>>& runs) {
  std::string s = "| method | batches | valid | median % | worst % | runtime median, ms |\n|---|---|---|---|---|---|\n";
  for (const auto& r : Rows(runs))
    s += "| " + r.method + " | " + std::to_string(r.batches) + " | " + r.valid + " | " + r.median + " | " + r.worst +
         " | " + r.runtime + " |\n";
  return s;
}

std::string BatchesCsv(const std::vector<std::pair<std::string, DivergenceBatches>>& runs) {
  std::string s = "method,batches,valid_percent,median_error_percent,max_error_percent,median_runtime_ms\n";
  for (auto r : Rows(runs)) {
    r.valid.resize(r.valid.size() - 2);  // the number without " %"
    s += r.method + "," + std::to_string(r.batches) + "," + r.valid + "," + r.median + "," + r.worst + "," + r.runtime +
         "\n";
  }
  return s;
}

Result<DivergenceBatches> RunBatches(TtcRunner* runner, int64_t from_us, int64_t to_us, int64_t batch_us,
                                     const DivergenceTruth& truth, const Progress& progress) {
  if (batch_us <= 0) return Status::InvalidArgument("the batch length must be positive");
  if (to_us - from_us < batch_us)
    return Status::InvalidArgument("the range (" + std::to_string(to_us - from_us) + " us) is shorter than one batch (" +
                                   std::to_string(batch_us) + " us)");
  DivergenceBatches out;
  const int64_t n = (to_us - from_us) / batch_us;
  std::vector<double> errors;
  size_t valid = 0;
  for (int64_t k = 0; k < n; ++k) {
    if (progress.cancelled()) return Status::Cancelled("TTC batches cancelled");
    progress.report(static_cast<double>(k) / static_cast<double>(n));
    DivergenceBatch b;
    b.t0_us = from_us + k * batch_us;
    b.t1_us = b.t0_us + batch_us;
    b.estimate.t_us = b.t0_us + batch_us / 2;
    auto e = runner->Single(b.t0_us, b.t1_us);
    if (e.ok()) {
      b.estimate = *e;
      b.reason = e->reason;
    } else {
      b.reason = e.status().message();  // no events in the batch, ...
    }
    b.gt_divergence = truth.at(b.t0_us, b.t1_us);
    if (b.estimate.valid) {
      ++valid;
      if (std::isfinite(b.gt_divergence) && b.gt_divergence != 0) {
        b.error_percent = 100.0 * std::fabs(b.estimate.a.z() - b.gt_divergence) / std::fabs(b.gt_divergence);
        errors.push_back(b.error_percent);
      }
    }
    out.batches.push_back(std::move(b));
  }
  progress.report(1.0);
  out.valid_fraction = static_cast<double>(valid) / static_cast<double>(n);
  out.scored = errors.size();
  if (!errors.empty()) {
    out.median_error_percent = eval::Percentile(errors, 0.5);
    out.max_error_percent = *std::max_element(errors.begin(), errors.end());
  }
  return out;
}

}  // namespace saccade::ttc
