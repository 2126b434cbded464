#include "engine/motion/cmax.h"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include <algorithm>
#include <cmath>

namespace saccade::motion {

std::array<double, kMaxWarpParams> ParameterPixelScale(const WindowEvents& ev, const WarpModel& model) {
  std::array<double, kMaxWarpParams> out;
  out.fill(1.0);
  const int P = model.num_params();
  const size_t n = ev.size();
  if (n == 0) return out;
  const size_t stride = std::max<size_t>(1, n / 4000);
  std::vector<std::vector<double>> mags(static_cast<size_t>(P));
  const double zero[kMaxWarpParams] = {0, 0, 0, 0, 0, 0};
  for (size_t i = 0; i < n; i += stride) {
    double wx, wy, jx[kMaxWarpParams], jy[kMaxWarpParams];
    model.apply(zero, ev.x[i], ev.y[i], ev.dt[i], &wx, &wy, jx, jy);
    for (int j = 0; j < P; ++j) mags[static_cast<size_t>(j)].push_back(std::hypot(ev.frame.fx * jx[j], ev.frame.fy * jy[j]));
  }
  for (int j = 0; j < P; ++j) {
    auto& m = mags[static_cast<size_t>(j)];
    const size_t k = std::min(m.size() - 1, m.size() * 95 / 100);
    std::nth_element(m.begin(), m.begin() + static_cast<ptrdiff_t>(k), m.end());
    out[static_cast<size_t>(j)] = m[k] > 0 ? m[k] : 1.0;
  }
  return out;
}

namespace {

// -contrast in scaled parameters z = theta * pixel_scale.
class NegativeContrast final : public ceres::FirstOrderFunction {
 public:
  NegativeContrast(ContrastFunction& fn, const std::array<double, kMaxWarpParams>& scale) : fn_(fn), scale_(scale) {}
  int NumParameters() const override { return fn_.num_params(); }
  bool Evaluate(const double* z, double* cost, double* gradient) const override {
    const int P = fn_.num_params();
    double theta[kMaxWarpParams], g[kMaxWarpParams];
    for (int j = 0; j < P; ++j) theta[j] = z[j] / scale_[static_cast<size_t>(j)];
    const double f = fn_.Evaluate(theta, gradient ? g : nullptr);
    if (!std::isfinite(f)) return false;
    *cost = -f;
    if (gradient)
      for (int j = 0; j < P; ++j) gradient[j] = -g[j] / scale_[static_cast<size_t>(j)];
    return true;
  }

 private:
  ContrastFunction& fn_;
  std::array<double, kMaxWarpParams> scale_;
};

void GridSearch(ContrastFunction& fn, const std::vector<std::vector<double>>& grid, double* theta, double* best) {
  const int P = fn.num_params();
  std::vector<size_t> idx(static_cast<size_t>(P), 0);
  double start[kMaxWarpParams];
  std::copy(theta, theta + P, start);
  *best = fn.Evaluate(theta);
  while (true) {
    double cand[kMaxWarpParams];
    bool any = false;
    for (int j = 0; j < P; ++j) {
      const auto& g = j < static_cast<int>(grid.size()) ? grid[static_cast<size_t>(j)] : std::vector<double>{};
      if (g.empty()) {
        cand[j] = start[j];
      } else {
        cand[j] = g[idx[static_cast<size_t>(j)]];
        any = true;
      }
    }
    if (!any) return;
    const double f = fn.Evaluate(cand);
    if (f > *best) {
      *best = f;
      std::copy(cand, cand + P, theta);
    }
    int j = 0;
    for (; j < P; ++j) {
      const auto& g = j < static_cast<int>(grid.size()) ? grid[static_cast<size_t>(j)] : std::vector<double>{};
      if (g.empty()) continue;
      if (++idx[static_cast<size_t>(j)] < g.size()) break;
      idx[static_cast<size_t>(j)] = 0;
    }
    if (j == P) return;
  }
}

}  // namespace

CmaxResult MaximizeContrast(ContrastFunction& fn, const double* theta0, const CmaxOptions& options) {
  CmaxResult r;
  const int P = fn.num_params();
  const size_t evals0 = fn.evaluations();
  double theta[kMaxWarpParams] = {0, 0, 0, 0, 0, 0};
  std::copy(theta0, theta0 + P, theta);
  double best = 0;
  if (!options.grid.empty()) GridSearch(fn, options.grid, theta, &best);
  else best = fn.Evaluate(theta);
  r.start_contrast = best;

  const auto scale = ParameterPixelScale(fn.events(), fn.model());
  double z[kMaxWarpParams];
  for (int j = 0; j < P; ++j) z[j] = theta[j] * scale[static_cast<size_t>(j)];
  ceres::GradientProblem problem(new NegativeContrast(fn, scale));
  ceres::GradientProblemSolver::Options so;
  so.line_search_direction_type = ceres::LBFGS;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = 1e-9;
  so.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(so, problem, z, &summary);
  for (int j = 0; j < P; ++j) r.theta[static_cast<size_t>(j)] = z[j] / scale[static_cast<size_t>(j)];
  r.contrast = fn.Evaluate(r.theta.data());
  if (!(r.contrast >= best) || !std::isfinite(r.contrast)) {  // never return worse than the start
    std::copy(theta, theta + P, r.theta.begin());
    r.contrast = best;
  }
  r.moved = !std::equal(theta, theta + P, r.theta.begin());
  // Ceres lists the start as iteration 0.
  r.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.termination = summary.message;
  r.evaluations = fn.evaluations() - evals0;
  return r;
}

}  // namespace saccade::motion
