// Normal flow from robust local plane fits to events (Benosman et al., 2014):
// around a point, the event times t(x, y) of a moving edge lie on a plane
// t = A dx + B dy + C; the normal flow is (A, B) / (A^2 + B^2) px/s, along the
// time gradient, with the normal speed 1 / |(A, B)| as its length.
#pragma once

#include <optional>
#include <vector>

#include "engine/motion/pixel_event_index.h"

namespace saccade::motion {

struct NormalFlowOptions {
  // The fit uses the (2r+1)^2 window (at most r = 16). Paper 000's code takes 9x9 (r = 4);
  // 7x7 halved e_TTC on the simulated sequences (docs/ACCURACY.md) at less cost.
  int radius_px = 3;
  int min_events = 12;          // events in the band (and at least 6 pixels)
  // Events are kept within a time band around the centre's time: the time the
  // edge needs to cross band_px pixels (from the time-gradient hint), at least min_band_s.
  double band_px = 6;
  double min_band_s = 0.002;
  int irls_iterations = 2;      // Cauchy-weighted refits
  double min_scale_s = 2e-4;    // floor of the robust residual scale
  double max_speed_px_s = 5000; // faster normal flows are rejected (a flat fit)
};

struct NormalFlow {
  double a = 0, b = 0;     // time gradient of the plane, s/px
  double t = 0;            // plane time at the centre, t - t_ref (s)
  double nx = 0, ny = 0;   // normal flow, px/s
  double rms_s = 0;        // weighted residual
  int events = 0;          // events used
};

// Consensus plane fit, for windows in which several edges cross the same pixels
// (texture moving a few pixels per window): every event of the (2r+1)^2 window is a
// sample, planes through the centre pixel's event nearest to t_centre_s and two
// other events are hypothesised (all pairs, or max_hypotheses random ones), and the
// plane with the most events on it, for its tolerance, wins; an event lies on a
// plane when it is within inlier_px pixels of the edge the plane places at its
// time. Least squares on the winner's events gives the result. No event is selected by its time, so the
// fitted slope is not flattened towards the centre's time, as a time band does.
struct ConsensusOptions {
  double inlier_px = 0.75;
  int min_inliers = 6;
  int max_hypotheses = 128;
  int max_samples = 192;
  double min_speed_px_per_window = 0.5;  // slower "edges" (|grad t| > span / this) are rejected
};
std::optional<NormalFlow> FitNormalFlowConsensus(const PixelEventIndex& index, int u, int v, double t_centre_s,
                                                 double window_span_s, const NormalFlowOptions& options = {},
                                                 const ConsensusOptions& consensus = {});

// Fits the plane around ROI-relative pixel (u, v) to the events of the window
// inside the time band (per pixel: their mean time, weighted by their count).
// t_centre_s and gradient_hint (s/px) are the expected time at the centre and the
// expected |time gradient|.
std::optional<NormalFlow> FitNormalFlow(const PixelEventIndex& index, int u, int v, double t_centre_s,
                                        double gradient_hint, const NormalFlowOptions& options = {});

}  // namespace saccade::motion
