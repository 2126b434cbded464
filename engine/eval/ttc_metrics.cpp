#include "engine/eval/ttc_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace saccade::eval {

double Interpolate(const std::vector<int64_t>& t_us, const std::vector<double>& v, int64_t t) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (t_us.empty() || t < t_us.front() || t > t_us.back()) return nan;
  const auto it = std::lower_bound(t_us.begin(), t_us.end(), t);
  const size_t k = static_cast<size_t>(it - t_us.begin());
  if (t_us[k] == t) return v[k];
  const double a = v[k - 1], b = v[k];
  if (!std::isfinite(a) || !std::isfinite(b)) return std::numeric_limits<double>::infinity();
  const double w = static_cast<double>(t - t_us[k - 1]) / static_cast<double>(t_us[k] - t_us[k - 1]);
  return a + w * (b - a);
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

TtcError TtcErrorOf(const std::vector<int64_t>& est_t, const std::vector<double>& est_ttc,
                    const std::vector<int64_t>& gt_t, const std::vector<double>& gt_ttc) {
  TtcError e;
  e.estimates = est_t.size();
  std::vector<double> err;
  for (size_t i = 0; i < est_t.size(); ++i) {
    const double gt = Interpolate(gt_t, gt_ttc, est_t[i]);
    if (!std::isfinite(gt) || gt <= 0) {
      ++e.no_ground_truth;
      continue;
    }
    if (!std::isfinite(est_ttc[i])) {
      ++e.unestimated;
      continue;
    }
    err.push_back(100.0 * std::fabs(est_ttc[i] - gt) / gt);
  }
  e.compared = err.size();
  if (err.empty()) {
    e.mean_percent = e.median_percent = e.p90_percent = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  e.mean_percent = std::accumulate(err.begin(), err.end(), 0.0) / static_cast<double>(err.size());
  e.median_percent = Percentile(err, 0.5);
  e.p90_percent = Percentile(err, 0.9);
  return e;
}

RuntimeStats RuntimeStatsOf(std::vector<double> r) {
  RuntimeStats s;
  s.count = r.size();
  if (r.empty()) return s;
  s.min_ms = *std::min_element(r.begin(), r.end());
  s.max_ms = *std::max_element(r.begin(), r.end());
  s.total_ms = std::accumulate(r.begin(), r.end(), 0.0);
  s.mean_ms = s.total_ms / static_cast<double>(r.size());
  s.median_ms = Percentile(std::move(r), 0.5);
  return s;
}

}  // namespace saccade::eval
