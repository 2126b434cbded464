#pragma once
// The sharpness of time-variant affine warps of a window's events, cheap enough to
// search: the scale of an estimate that warps the events sharpest.
//
// Normal flows measured on sparse, slowly moving edges come out too fast: where an
// edge moves a few pixels per window, each pixel's event time is set more by the
// phase of its contrast threshold than by the edge, and a plane fitted to such times
// is flattened (on ventral-landing the fitted speeds are 1.6x the truth at 4 px/s,
// 1.2x at 8 px/s, right from 16 px/s). The bias is common to the flows, so the
// linear solve's motion has the right focus of expansion and too large a magnitude;
// the events themselves tell the magnitude: along s a, the warp that stacks them
// sharpest.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/motion/window_events.h"

namespace saccade::ttc {

// The variance of the image of bilinear votes of the events warped by a (the
// time-variant affine model, motion/warp.h), without blur, over `roi` (undistorted
// pixels). Windows of more than max_events events use an even subsample of them.
// The votes and their sum of squares are made per event, with no pass over the
// image: a whole sensor holds ten times more pixels than a sparse batch has events.
class TvAffineSharpness {
 public:
  TvAffineSharpness(const motion::WindowEvents& events, const motion::PixelRoi& roi, size_t max_events = 20000);
  double operator()(const Eigen::Vector3d& a);
  size_t events() const { return u_.size(); }
  int evaluations() const { return evaluations_; }

 private:
  int w_, h_;
  double fx_, fy_;
  // Per event (in the window's order: by image row): its ROI position, its offset from the principal point
  // and its dt.
  std::vector<float> u_, v_, px_, py_, dt_;
  std::vector<float> ax_, ay_;
  std::vector<int32_t> base_;
  std::vector<float>* image_ = nullptr;  // zero between evaluations
  int evaluations_ = 0;
};

struct ScaleSearchOptions {
  // The search runs where the median normal flow moves less than this over the
  // window (measured; the fits overstate slow flows). From 8 px of true motion on,
  // ventral-landing's flows are unbiased; the simulated cars and sliders move 17 px
  // and more per window.
  double max_flow_px = 12;
  int iterations = 7;      // golden-section steps (0: no search)
  double min_scale = 0.5;  // the bracket searched, in multiples of the estimate
  double max_scale = 1.3;
  size_t max_events = 20000;
};

struct ScaleSearch {
  double scale = 1;      // the sharpest scale found (1 when none beats the estimate, or at_edge)
  bool at_edge = false;  // the sharpest lay at the bracket's edge: not applied
  double sharpness = 0;  // its value
  double start = 0;      // the estimate's own (scale 1)
};

// `start`: f(a), when the caller has it already.
ScaleSearch SharpestScale(TvAffineSharpness& sharpness, const Eigen::Vector3d& a, const ScaleSearchOptions& options = {},
                          std::optional<double> start = std::nullopt);

}  // namespace saccade::ttc
