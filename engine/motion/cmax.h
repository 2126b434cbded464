// Contrast maximisation: the warp parameters that make the IWE sharpest.
//
// A single scalar is maximised, so least squares does not apply (a one-residual
// Jacobian has rank 1); the solver is Ceres' GradientProblemSolver (line search,
// LBFGS) on -contrast with the analytic gradient of ContrastFunction, optionally
// started from the best point of a coarse grid. Parameters are rescaled so that a
// unit step moves the events by about a pixel, which keeps the line search well posed.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/motion/contrast.h"

namespace saccade::motion {

struct CmaxOptions {
  ContrastOptions contrast;
  int max_iterations = 60;
  double function_tolerance = 1e-7;   // relative change of the contrast
  double gradient_tolerance = 1e-10;
  // Coarse grid: candidate values per parameter (empty: that parameter stays at its
  // start value); every combination is evaluated and the best starts the solver.
  std::vector<std::vector<double>> grid;
};

struct CmaxResult {
  std::array<double, kMaxWarpParams> theta{};
  double contrast = 0;          // objective at theta
  double start_contrast = 0;    // objective at the start (after the grid)
  int iterations = 0;
  size_t evaluations = 0;
  bool converged = false;       // the solver met its tolerances (not its iteration limit or a failed line search)
  bool moved = false;           // theta differs from the start (after the grid)
  std::string termination;      // the solver's own account of why it stopped
};

// Maximises the contrast of `fn` from theta0 (num_params values).
CmaxResult MaximizeContrast(ContrastFunction& fn, const double* theta0, const CmaxOptions& options = {});

// Displacement in pixels per unit of each parameter for the events of `fn`'s window
// (the 95th percentile over events of |dW/dtheta_j| in pixels); used for scaling.
std::array<double, kMaxWarpParams> ParameterPixelScale(const WindowEvents& events, const WarpModel& model);

}  // namespace saccade::motion
