// TTC over a sequence: windows of events inside the target's box (by a fixed event
// count or a fixed duration), stepped over a time range, each estimated by one of
// the methods, gated, with the previous estimate kept when a window fails.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/event_span.h"
#include "engine/core/progress.h"
#include "engine/io/frames.h"
#include "engine/motion/cmax.h"
#include "engine/ttc/box_track.h"
#include "engine/ttc/ettc.h"
#include "engine/ttc/rgb_ttc.h"

namespace saccade::ttc {

enum class TtcMethod {
  kEttc,          // paper 000: LTS, normal flow, linear solve, LTS registration; magnitude by sharpness
  kEttcCmax,      // paper 000's "Our Init + CMax": ettc, then CMax with the time-variant affine model
  kCmaxAffine,    // CMax, constant affine flow (6 parameters) from zero; divergence = trace / 2
  kCmaxTvAffine,  // CMax, time-variant affine model from zero
  kScaling,       // CMax, scaling about the box centre (1 parameter) from zero
  kRgb,           // RGB frames: ORB matches in the box, similarity scale rate
};
const char* TtcMethodName(TtcMethod m);  // ettc, ettc-cmax, cmax-affine, cmax-tv-affine, scaling, rgb-foe
std::optional<TtcMethod> ParseTtcMethod(const std::string& name);
std::vector<TtcMethod> AllTtcMethods();

struct TtcRunOptions {
  TtcMethod method = TtcMethod::kEttc;
  size_t events_per_estimate = 0;  // > 0: windows of this many events in the box (ending at the step time)
  // Otherwise, > 0: windows over which the box grew by this fraction (paper 000 grows
  // its windows until the box is 40 px larger; a relative growth keeps the expansion
  // seen per window the same at every distance).
  double growth = 0;
  // Otherwise, > 0: windows over which the box grew by this many pixels (mean of width
  // and height), as paper 000 (40 px): long windows for distant targets, short ones close by.
  double growth_px = 0;
  // Windows with more box events are thinned evenly to this many (0: keep all).
  size_t max_events = 400000;
  int64_t window_us = 200000;      // otherwise: windows of this duration
  int64_t min_window_us = 20000;   // shortest growth window
  int64_t max_window_us = 3000000; // cap of event-count and growth windows
  int64_t step_us = 50000;         // 20 Hz, as paper 000
  double box_shrink = 0;           // fraction of the box's size removed on each side (paper: 0.08)
  double inner_fraction = 0;       // > 0: drop events inside the box shrunk by this fraction (an annulus)
  int roi_margin_px = 8;           // LTS / IWE region: the box at t_ref grown by this
  size_t min_events = 2000;        // fewer events in a window: no estimate
  double ttc_min_s = 0.1, ttc_max_s = 30;  // gate; outside it the previous estimate is kept
  EttcOptions ettc;
  motion::CmaxOptions cmax;
  bool cmax_grid = false;          // CMax methods: start from the best of a coarse divergence grid
  RgbTtcOptions rgb;
};

struct TtcEstimate {
  int64_t t_us = 0;            // reference time of the window (its midpoint)
  int64_t window_begin_us = 0, window_end_us = 0;
  double ttc_s = std::numeric_limits<double>::infinity();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // (a_x, a_y, a_z); a_z = divergence for every method
  // False when the method estimates the divergence alone (rgb-foe: the box's
  // scale change), so a_x, a_y and the focus of expansion are not estimates.
  bool has_foe = true;
  double iwe_contrast = std::numeric_limits<double>::quiet_NaN();  // normalised variance with a
  size_t n_events = 0;         // events in the window (matches for rgb-foe)
  double runtime_ms = 0;       // the estimator alone (not reading the events)
  bool valid = false;          // false: no estimate, or gated out (then the previous one is reported: fallback)
  bool fallback = false;
  std::string reason;          // why the estimate is not valid (empty when valid)
  std::string init;            // ettc-cmax: where CMax started, "linear" (ettc's estimate) or "grid"
  std::string normal_flow;     // ettc, ettc-cmax: the normal-flow fit used ("band", "consensus" or "lts")
  std::string registration;    // ettc, ettc-cmax: "applied", or "kept the linear estimate (sharper)" (empty: not run)
  double scale = std::numeric_limits<double>::quiet_NaN();  // ettc: the factor the sharpness search applied (NaN: not run)
};

// CSV header and row: t_us,ttc_s,a_x,a_y,a_z,iwe_contrast,n_events,runtime_ms,valid,fallback_ttc_s,reason.
// An invalid estimate leaves ttc_s, a_* and iwe_contrast empty (a fallback's value
// goes to fallback_ttc_s); ttc_s is also empty for a valid estimate without expansion
// (a_z <= 0: no collision ahead), a_x and a_y for a method that estimates no focus
// of expansion. Commas in the reason are written as semicolons.
std::string TtcCsvHeader();
std::string TtcCsvRow(const TtcEstimate& e);

// Everything an estimator needs about the sequence. Frames and rgb_track only for rgb-foe.
struct TtcInputs {
  EventSpan events;
  motion::Undistorter undistorter;
  BoxTrack track;             // event camera
  io::FrameSource* frames = nullptr;
  int64_t frames_shift_us = 0;  // frame timestamp + this = event clock (FramesShiftUs)
  BoxTrack rgb_track;           // on the frames' own clock, as RGB annotations are
};

class TtcRunner {
 public:
  TtcRunner(TtcInputs inputs, TtcRunOptions options);

  // Estimates at every step time in [from_us, to_us], the window ending at that time.
  // on_estimate sees each estimate as it is made (after gating).
  Result<std::vector<TtcEstimate>> Run(int64_t from_us, int64_t to_us, const Progress& progress = Progress(),
                                       const std::function<void(const TtcEstimate&)>& on_estimate = {});
  // One estimate over all box events in [from_us, to_us) (no gating).
  Result<TtcEstimate> Single(int64_t from_us, int64_t to_us);

  // The raw estimate of the window ending at t_end_us (no gating); nullopt when the
  // window has too few events or would start before the range of the last Run.
  // window / roi, when given, receive the window's events and region (for display).
  // why, when given, receives the reason when there is no estimate.
  std::optional<TtcEstimate> EstimateWindow(int64_t t_end_us, motion::WindowEvents* window = nullptr,
                                            motion::PixelRoi* roi = nullptr, std::string* why = nullptr);
  // The window's events (as the estimator sees them) and the ROI, for display.
  bool GatherWindow(int64_t begin_us, int64_t end_us, size_t max_events, motion::WindowEvents* out,
                    motion::PixelRoi* roi) const;

 private:
  std::optional<TtcEstimate> Estimate(const motion::WindowEvents& w, const motion::PixelRoi& roi);
  std::optional<TtcEstimate> EstimateRgb(int64_t t_end_us, std::string* why = nullptr);
  void Gate(TtcEstimate* e);

  TtcInputs in_;
  TtcRunOptions opt_;
  std::optional<TtcEstimate> last_valid_;
  int64_t range_begin_us_ = INT64_MIN;
};

}  // namespace saccade::ttc
