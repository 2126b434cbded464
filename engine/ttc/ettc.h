// Paper 000's event-aided TTC estimator (Li et al., ECCV 2024), as restated in
// the reference notes: linear time surface of the window -> contour points
// balanced by gradient direction -> normal flow by plane fits -> robust linear
// solve for a = (a_x, a_y, a_z) -> registration of the points on the smoothed
// LTS (Geman-McClure weights, analytic Jacobian) -> TTC = 1 / a_z.
//
// Conventions (pinned by unit tests): p normalised, dt = t_ref - t_k, flow
// u = A(p; a) / (1 + a_z dt) with A = (a_z x - a_x, a_z y - a_y), normal flow
// n = grad t / |grad t|^2, and one row per point
//   [n_x, n_y, dt |n|^2 - p . n] . a = -|n|^2.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/motion/normal_flow.h"
#include "engine/motion/window_events.h"
#include "engine/repr/linear_time_surface.h"
#include "engine/ttc/scale_search.h"

namespace saccade::ttc {

// One normal-flow constraint: point p (normalised), dt = t_ref - t_k (s), normal flow n (normalised / s).
struct FlowRow {
  double x = 0, y = 0, dt = 0, nx = 0, ny = 0;
};

struct LinearSolve {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  int rows = 0;
  int inliers = 0;     // |geometric residual| < 3 robust scales
  double scale = 0;    // robust scale of the geometric residual (normalised / s)
  bool ok = false;
};

// Least squares on the rows divided by |n| (the geometric normal-flow error), then
// `irls_iterations` Cauchy-weighted refits with the scale from the median residual.
// ok when there are at least min_rows rows and 40 % of them are inliers.
LinearSolve SolveLinear(const std::vector<FlowRow>& rows, int irls_iterations = 6, int min_rows = 8);

// A sampled contour point for registration: normalised p and dt = t_ref - t_k.
struct ContourPoint {
  double x = 0, y = 0, dt = 0;
};

struct RegistrationOptions {
  int max_iterations = 10;
  // Geman-McClure: cost sum c r^2 / (c + r^2), c = scale^2. The authors use 0.2 s,
  // which is no robustness at all for ms residuals; <= 0 means 2.5 % of the window span.
  double scale_s = 0;
  double scale_fraction = 0.025;
};

struct Registration {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double cost = 0, start_cost = 0;
  int iterations = 0;
  bool ok = false;
};

// The residual of each point: the smoothed LTS (seconds, to t_ref) at the point
// warped to t_ref; points warped outside the surface get a constant residual.
// Returns the cost and, when given, its gradient and Gauss-Newton matrix.
double RegistrationCost(const repr::LinearTimeSurface& lts, const motion::PixelFrame& frame,
                        const std::vector<ContourPoint>& points, const Eigen::Vector3d& a, double scale_s,
                        Eigen::Vector3d* gradient = nullptr, Eigen::Matrix3d* gauss_newton = nullptr);

// Levenberg-Marquardt on RegistrationCost from a0.
Registration Register(const repr::LinearTimeSurface& lts, const motion::PixelFrame& frame,
                      const std::vector<ContourPoint>& points, const Eigen::Vector3d& a0,
                      const RegistrationOptions& options = {});

// Where the normal flow of a contour point comes from.
enum class FlowSource {
  // Plane fits to the window's events around the point (default): in a time band
  // (kBand), or, in windows where several edges cross the same pixels (the
  // PixelEventIndex's RecrossedShare above EttcOptions::recrossed_share), by consensus.
  kPlaneFit,
  kBand,        // always the time-band fit (motion::FitNormalFlow)
  kConsensus,   // always the consensus fit (motion::FitNormalFlowConsensus), one pixel wider
  kLtsGradient, // the smoothed LTS's Sobel gradient at the point (fast; no pass over the events)
};

struct EttcOptions {
  FlowSource flow_source = FlowSource::kPlaneFit;
  repr::LtsOptions lts;
  motion::NormalFlowOptions flow;
  motion::ConsensusOptions consensus;
  // kPlaneFit: the share of re-crossed pixels above which the consensus fit is used.
  // Outlines passing once (the simulated cars and sliders) stay below 0.6; slowly
  // moving texture (ventral-landing) is above 0.65.
  double recrossed_share = 0.65;
  double min_gradient_sq = 1e-7;        // (s/px)^2: flatter LTS pixels are not contour
  double max_second_derivative = 1e-3;  // (s/px^2)^2: curvature energy bound of the contour band
  int points_per_quadrant = 150;        // of gradient direction (the paper: 4 x 500)
  int min_points = 40;
  int linear_iterations = 6;
  bool refine = true;                   // registration after the linear solve
  RegistrationOptions registration;
  // The estimate's magnitude taken from the events' sharpness (scale_search.h):
  // normal flows of slowly moving, sparse edges come out too fast.
  ScaleSearchOptions scale_search;
  unsigned seed = 1;
};

struct EttcEstimate {
  Eigen::Vector3d a_linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();   // final (refined when refine)
  bool linear_ok = false;
  bool ok = false;
  int points = 0;   // contour points sampled
  int flows = 0;    // normal flows fitted
  const char* normal_flow = "";  // which fit gave them: "band", "consensus" or "lts"
  double recrossed = 0;          // the window's share of re-crossed pixels (plane fits)
  double flow_px = 0;            // median normal-flow displacement over the window, px
  LinearSolve linear;
  Registration registration;
  std::vector<ContourPoint> contour;  // the sampled points (for display and for CMax)
  std::string reason;  // why there is no estimate (empty when ok)
};

// The whole estimate for the events of one window; the LTS, flows and points live in roi.
EttcEstimate EstimateEttc(const motion::WindowEvents& events, const motion::PixelRoi& roi,
                          const EttcOptions& options = {});

}  // namespace saccade::ttc
