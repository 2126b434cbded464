#include "engine/ttc/ablation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace saccade::ttc {

AblationRow Summarize(const std::string& method, const std::vector<TtcEstimate>& estimates, const io::TtcSeries& gt) {
  AblationRow r;
  r.method = method;
  r.estimates = estimates.size();
  std::vector<int64_t> t;
  std::vector<double> v, rt;
  for (const auto& e : estimates) {
    t.push_back(e.t_us);
    v.push_back(e.ttc_s);
    rt.push_back(e.runtime_ms);
    r.valid += e.valid ? 1 : 0;
    if (e.valid) continue;
    const std::string why = e.reason.empty() ? "no reason given" : e.reason;
    auto it = std::find_if(r.reasons.begin(), r.reasons.end(), [&](const auto& p) { return p.first == why; });
    if (it == r.reasons.end()) r.reasons.emplace_back(why, 1);
    else ++it->second;
  }
  std::stable_sort(r.reasons.begin(), r.reasons.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  r.error = eval::TtcErrorOf(t, v, gt.t_us, gt.ttc_s);
  r.runtime = eval::RuntimeStatsOf(rt);
  return r;
}

namespace {

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof(b), "%.*f", digits, v);
  return b;
}

}  // namespace

std::string AblationCsv(const std::vector<AblationRow>& rows) {
  std::ostringstream s;
  s << "method,estimates,valid,compared,left_out_no_ttc,left_out_no_gt,e_ttc_percent,median_error_percent,"
       "p90_error_percent,median_runtime_ms,mean_runtime_ms,max_runtime_ms\n";
  for (const auto& r : rows)
    s << r.method << ',' << r.estimates << ',' << r.valid << ',' << r.error.compared << ',' << r.error.unestimated << ','
      << r.error.no_ground_truth << ',' << Num(r.error.mean_percent, 3) << ','
      << Num(r.error.median_percent, 3) << ',' << Num(r.error.p90_percent, 3) << ',' << Num(r.runtime.median_ms, 3)
      << ',' << Num(r.runtime.mean_ms, 3) << ',' << Num(r.runtime.max_ms, 3) << '\n';
  return s.str();
}

std::string AblationMarkdown(const std::vector<AblationRow>& rows) {
  std::ostringstream s;
  // The errors are over the compared estimates; the ones left out are counted beside them
  // (no finite TTC estimate, or no finite ground truth at their time).
  s << "| method | estimates (valid) | compared (left out: no TTC / no GT) | e_TTC % | median % | p90 % | runtime "
       "median / mean / max, ms |\n";
  s << "|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows)
    s << "| " << r.method << " | " << r.estimates << " (" << r.valid << ") | " << r.error.compared << " ("
      << r.error.unestimated << " / " << r.error.no_ground_truth << ") | " << Num(r.error.mean_percent, 2) << " | "
      << Num(r.error.median_percent, 2) << " | " << Num(r.error.p90_percent, 2) << " | "
      << Num(r.runtime.median_ms, 1) << " / " << Num(r.runtime.mean_ms, 1) << " / " << Num(r.runtime.max_ms, 1) << " |\n";
  return s.str();
}

}  // namespace saccade::ttc
