// RGB-frame baseline: the target's scale change between two frames. ORB features
// (SURF is not free) are matched inside the box of each frame, a 4-DOF similarity
// is fitted by RANSAC, and its scale s = Z_prev / Z_cur gives TTC = dt / (s - 1).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "engine/ttc/box_track.h"

namespace saccade::ttc {

struct RgbTtcOptions {
  int features = 800;
  double ransac_px = 2.0;
  int min_matches = 12;
  double box_margin = 0.05;  // grow the box by this fraction on each side
  double min_growth = 0.1;   // compare with the frame where the box was this much smaller
  int64_t max_gap_us = 1000000;
};

struct RgbTtcResult {
  bool ok = false;
  double scale = 1;       // size in the current frame over size in the previous one
  double divergence = 0;  // (s - 1) / dt, 1/s
  int matches = 0, inliers = 0;
};

// prev / cur: 8-bit frames (grey or BGR) dt_s apart, with the target's box in each.
RgbTtcResult EstimateRgbTtc(const cv::Mat& prev, const Rect& prev_box, const cv::Mat& cur, const Rect& cur_box,
                            double dt_s, const RgbTtcOptions& options = {});

}  // namespace saccade::ttc
