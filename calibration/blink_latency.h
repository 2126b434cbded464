// Sub-pixel board corners from the timing of a blinking board's events.
//
// With a long refractory period (the bias setting blinking-pattern calibration
// uses) each screen switch gives one event per pixel and polarity, so the share
// of flash periods in which a pixel fired (BlinkBoardImage) is nearly binary: a
// pixel fires whenever its contrast change passes the threshold, whether the
// flashing square covers all of it or a fifth. What does depend on the coverage
// is when it fires. A screen changes its light over a transition time; a pixel
// a share `a` of which the square covers sees its intensity fall (or rise) `a`
// times as fast as a covered one, so it reaches its threshold about 1 / a times
// as late after the transition began. The delay of each pixel's first event
// after its switch therefore grades the squares' edges by coverage.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "calibration/blink.h"
#include "calibration/corners.h"
#include "engine/core/event_span.h"

namespace saccade::calib {

// Each pixel's mean delay over a still interval. For each flash period and
// polarity the switch's onset is the 1st percentile of that polarity's event
// times in the period, and a pixel's delay its first event's time after the
// onset. Pixels that fired both polarities in at least half the periods have a
// delay; the others are NaN.
struct BlinkDelays {
  cv::Mat delay_us;           // CV_32F, the sensor's size
  double median_us = 0;       // d0: the median delay of the pixels that have one (inside the squares)
  double late_us = 0;         // d1: their 99th percentile (the edges' pixels that barely fired)
  bool empty() const { return delay_us.empty(); }
};
BlinkDelays MeasureBlinkDelays(const EventSpan& events, int width, int height, const std::vector<BlinkFrame>& frames,
                               const StillInterval& still);

// The leads tried, in units of d1 - d0 (see LatencyImage).
const std::vector<double>& LatencyLeads();

// The latency image (8-bit): 255 * (1 - c) where a pixel has a delay d, with the
// coverage estimate c = (d0 + s) / (max(d, d0) + s), s = lead * (d1 - d0): the
// transition is taken to have begun s before the onset. Pixels without a delay
// are white, like the board's steady background. Empty when `delays` is.
cv::Mat LatencyImage(const BlinkDelays& delays, double lead);

// Refines `corners` (found in the share image) by cornerSubPix on a latency image
// smoothed by a Gaussian of 0.8 px, half window a third of the corners' spacing
// (2..7 px). Returns false, leaving `corners` as they are, when the image is empty
// or a corner would move by more than a quarter of the spacing.
bool RefineCornersByLatency(const cv::Mat& latency_image, const cv::Size& pattern, std::vector<cv::Point2f>* corners);

}  // namespace saccade::calib
