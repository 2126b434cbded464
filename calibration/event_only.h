// Calibration of an event camera alone from a blinking checkerboard: the flash
// period is measured from the events, the blink of each still pose is integrated
// into a board image (the share of flash periods in which each pixel fired both
// polarities), the board's corners are found in it, and the camera is calibrated
// with standard deviations, per-view errors (RMS and mean) and proposed outliers.
// Each recording is searched for still poses; a recording too short to hold a
// still run of BlinkOptions::min_still_us is taken whole as one pose.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibration/blink.h"
#include "calibration/calibrate.h"
#include "engine/core/event_span.h"

namespace saccade::calib {

struct BlinkPeriod {
  int64_t period_us = 0;
  double strength = 0;  // normalised autocorrelation of the ON-minus-OFF rate at the period (1 = perfectly periodic)
};

// The flash period of a blinking screen, from the ON-minus-OFF event rate: the
// shortest strong peak of its autocorrelation, refined by epoch folding (the
// period whose folded profile has the most variance). Fails, saying why, when the
// events show no periodic blink between min_us and max_us.
Result<BlinkPeriod> EstimateBlinkPeriod(const EventSpan& events, int64_t min_us = 2000, int64_t max_us = 500000);

enum class CornerSource { kAuto, kShare, kLatency };
const char* CornerSourceName(CornerSource s);  // "auto", "share", "latency"
std::optional<CornerSource> ParseCornerSource(const std::string& name);

struct EventRecordingInput {
  std::string source;  // shown in the views' names (a file name)
  EventSpan events;    // must outlive the call
  int width = 0, height = 0;
};

struct EventCalibrationOptions {
  BlinkOptions blink;
  bool estimate_period = true;  // measure each recording's flash period (else blink.period_us)
  MonoOptions mono;
  Detector detector = Detector::kAuto;
  // With fewer views than this, a radtan model holds k3 and the tangential terms at
  // zero (MATLAB's default of two radial coefficients) unless full_distortion: on
  // the six real DVS128 poses the five-coefficient fit moved fx by up to 19 px
  // (2.3 of its standard deviations) when one pose was left out, the reduced one
  // by at most 2.2 px (0.8).
  size_t few_views = 10;
  bool full_distortion = false;
  // Which corners calibrate the camera: those of the share image, those refined on
  // the latency image (blink_latency.h), or (kAuto) whichever set the camera model
  // fits with the smaller RMS reprojection error. On calibration-rig the latency
  // corners are 0.075 px RMS from the truth against 0.17-0.20 px; on the real
  // DVS128 poses (squares of 6-9 px, noisy delays) they fit worse and are not taken.
  CornerSource corners = CornerSource::kAuto;
};

struct EventCalibrationView {
  std::string name, source;
  int64_t t0_us = 0, t1_us = 0;  // the still interval
  int64_t period_us = 0;         // the flash period used
  int periods = 0;               // flash periods integrated
  cv::Mat image;                 // the board image (8-bit, the sensor's size)
  CornerView corners;
  bool used = false;             // in the calibration
  double rms_px = 0, mean_px = 0;  // its reprojection errors when used
  std::string note;              // why it has no corners or was not used
};

// Which corner set a camera was fitted to (never kAuto), and the RMS reprojection
// error of each set that was fitted (0: not fitted).
struct CornerFits {
  CornerSource used = CornerSource::kShare;
  double share_rms_px = 0, latency_rms_px = 0;
  double lead = 0;  // the lead (LatencyImage) of the best-fitting latency corners
};

struct EventCalibration {
  MonoResult mono;
  std::vector<EventCalibrationView> views;
  cv::Mat coverage;              // CoverageMap of the used views, 8 x 8 cells
  double coverage_fraction = 0;
  std::string model_note;        // set when the distortion model was reduced (few_views)
  CornerFits corner_fits;        // which corners the result was fitted to, and how well each set fitted
  size_t latency_views = 0;      // views whose corners the latency image refined
};

// Calibrates one camera from the share image's corners and from each lead's
// latency-refined ones (by_lead[l][i] is share[i] refined at LatencyLeads()[l];
// by_lead may be empty) and keeps, per `want`, the share corners, the best-fitting
// lead's, or (kAuto) whichever set the camera model fits with the smaller RMS.
struct CornerChoice {
  MonoResult mono;
  CornerFits fits;
  std::vector<CornerView> corners;  // the views' corners used (share's order)
};
Result<CornerChoice> CalibrateWithBestCorners(const std::vector<CornerView>& share,
                                              const std::vector<std::vector<CornerView>>& by_lead,
                                              const CheckerboardOptions& board, const MonoOptions& options,
                                              CornerSource want);
// One line for a person: which corners were used and the RMS of each set.
std::string DescribeCornerFits(const CornerFits& fits);

// The board image of a still interval: 255 * (1 - share of its flash periods in
// which a pixel fired both polarities), so the flashing squares are dark and their
// edges grey (unlike the median-filtered masks, whose corners are rounded).
cv::Mat BlinkBoardImage(const EventSpan& events, int width, int height, const std::vector<BlinkFrame>& frames,
                        const StillInterval& still);

// Corners in a board image; small images (event sensors of a few hundred pixels)
// are searched at an integer multiple of their size and the corners brought back.
CornerView DetectBoardInBlinkImage(const cv::Mat& image, const CheckerboardOptions& board, Detector detector,
                                   const std::string& name);

Result<EventCalibration> CalibrateEventCamera(const std::vector<EventRecordingInput>& recordings,
                                              const CheckerboardOptions& board, const EventCalibrationOptions& options,
                                              const Progress& progress = Progress());

// A view's board image, enlarged, with its corners (green, the first one red) and,
// when used, their reprojection through `calibration` (magenta).
cv::Mat DrawEventView(const EventCalibrationView& view, const EventCalibration& calibration,
                      const CheckerboardOptions& board, int scale = 4);
// The sensor with every used view's corners, each view in its own colour, and the
// 8 x 8 coverage grid (cells without corners shaded).
cv::Mat DrawEventCoverage(const EventCalibration& calibration, int width, int height, int scale = 4);

}  // namespace saccade::calib
