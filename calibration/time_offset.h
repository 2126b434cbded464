// The offset between an event camera's clock and an RGB camera's, from the
// blinking board itself (no trigger cable):
//  - fine, modulo the flash period P: the events give the instants the screen
//    switches (the board appears with a burst of OFF events, leaves with ON ones);
//    each RGB frame taken during a still pose shows the board with a contrast
//    proportional to the share of its exposure during which the board was shown.
//    The offset d minimises sum_j (v_j - m(t_j + d))^2 over the frames, with v_j
//    the frame's contrast over its pose's full contrast and m the share of an
//    exposure around t on the board. A pixel fires at its first threshold crossing,
//    early in the screen's transition, so the bursts mark each switch's start; the
//    screen's switching time (a linear ramp) is fitted together with d. Its standard deviation is that of a
//    least-squares fit, s / sqrt(sum_j m'(t_j + d)^2), s the residual RMS.
//  - coarse, for the whole number of periods: the rig's moves. Each pose's still
//    interval is found in both cameras (the events' masks and the RGB frames'
//    background departing from the pose's own); the median shift of the
//    intervals' centres picks the period.
// Convention as the rig's rgb_time_offset_us: t_event = t_rgb + offset.
#pragma once

#include <string>
#include <vector>

#include "calibration/blink.h"
#include "engine/core/event_span.h"
#include "engine/core/progress.h"
#include "engine/io/frames.h"

namespace saccade::calib {

struct TimeOffsetOptions {
  int64_t exposure_us = 0;        // the RGB camera's exposure (required)
  int64_t search_us = 150000;     // the coarse search spans +- this
  int64_t edge_margin_us = 80000; // frames this close to a still interval's ends are not used for the fine fit
  double gamma = 2.2;             // the frames' encoding: luminance = value^gamma (sRGB-like; 1 for linear data)
  double event_threshold = 0.2;   // the event camera's contrast threshold (log luminance), for its delay into a switch
};

struct TimeOffsetEstimate {
  int64_t offset_us = 0;          // t_event = t_rgb + offset
  double std_us = 0;              // of the fine fit
  double fine_us = 0;             // the fine offset, in [-P/2, P/2)
  double coarse_us = 0;           // the moves' alignment
  double coarse_spread_us = 0;    // standard deviation of the poses' alignments
  int coarse_poses = 0;           // poses in the coarse alignment
  int64_t period_us = 0;
  double board_on_phase_us = 0;   // event clock: when, in each period, the board appears (OFF burst)
  double board_off_phase_us = 0;  // and leaves (ON burst)
  double ramp_us = 0;             // the screen's switching time, fitted
  double contrast_ratio = 0;      // white over dark squares' luminance in the RGB views
  int frames = 0;                 // frames in the fine fit
  double residual_rms = 0;        // of the normalised contrasts
  std::string note;               // e.g. the whole number of periods is uncertain
};

// The share of an exposure of `exposure_us` centred at phase `phase_us` (in [0, P))
// during which the board, shown from phase `on_us` to phase `off_us` (circular),
// was on the screen.
// The screen takes `ramp_us` to switch, linearly, from the instants the events mark.
double BoardShare(double phase_us, double on_us, double off_us, double period_us, double exposure_us, double ramp_us = 0);

// `poses`: the still intervals with their RGB views (ExtractPosePairs); poses
// without an RGB view of the board are skipped. `blink`: the flash periods.
Result<TimeOffsetEstimate> EstimateRgbTimeOffset(const EventSpan& events, const std::vector<BlinkFrame>& blink,
                                                 const std::vector<PosePair>& poses, io::FrameSource* frames,
                                                 const CheckerboardOptions& board, int64_t period_us,
                                                 const TimeOffsetOptions& options, const Progress& progress = Progress());

}  // namespace saccade::calib
