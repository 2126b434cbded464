// Synthetic windows with exactly known motion, for the motion and TTC tests and
// benchmarks: events whose positions at t_ref lie on known shapes and whose
// positions at their own times follow a warp model exactly.
#pragma once

#include <vector>

#include "engine/core/event.h"
#include "engine/motion/warp.h"
#include "engine/motion/window_events.h"

namespace saccade::test {

// Inverse of the model's warp: the position at dt (= t_ref - t) of the point that
// is at q at t_ref.
void InverseWarp(const motion::WarpModel& m, const double* theta, double qx, double qy, double dt, double* px,
                 double* py);

// `count` events of a window of length span_s centred on t_ref: each picks one of
// `spots` fixed reference points (normalised, inside the ROI of the frame) and a
// uniform time, and sits where the model carries that point at that time.
motion::WindowEvents SpotWindow(const motion::WarpModel& m, const double* theta, const motion::PixelFrame& frame,
                                const motion::PixelRoi& roi, size_t count, int spots, double span_s, unsigned seed);

// A looming scene for paper 000's model (a fronto-parallel plane with constant
// velocity; a = nu / Z(t_ref)): rings of radius 12..40 px drawn on the plane in
// the reference image, each edge passing through pixels as the plane approaches.
// Returns integer-pixel events over [t_ref - span/2, t_ref + span/2] sorted by time,
// both polarities (the inner side of a ring is OFF when it grows).
struct LoomingScene {
  double a_x = 0, a_y = 0, a_z = 0;  // normalised / s
  motion::PixelFrame frame{400, 400, 160, 120};
  motion::PixelRoi roi{20, 10, 300, 230};
  int rings = 14;
  double span_s = 0.2;
  int64_t t_ref_us = 1000000;
  int repeats = 1;  // events per pixel crossing (a few microseconds apart, as real pixels fire bursts)
  unsigned seed = 1;
};
std::vector<Event> LoomingEvents(const LoomingScene& scene);
// Its events as the estimators take them: a 320x240 window referenced to t_ref_us.
motion::WindowEvents LoomingWindow(const LoomingScene& scene);

}  // namespace saccade::test
