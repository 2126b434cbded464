// Checkerboard views from a blinking screen: an event camera sees nothing of a
// still board, so the board flashes. Per flash period, the pixels that fired both
// polarities form a mask (Metavision's blinking-pattern method: enough blinking
// pixels, few one-polarity pixels, a median blur); the rig's still intervals are
// where consecutive masks agree; each still interval gives one event view (the
// majority mask over its periods) and one RGB view (its sharpest frame with the
// board), paired by time.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "calibration/corners.h"
#include "engine/core/event_span.h"
#include "engine/core/progress.h"
#include "engine/io/frames.h"

namespace saccade::calib {

struct BlinkOptions {
  int64_t period_us = 10000;        // the screen's flash period
  int min_blinking_pixels = 500;    // fewer: no board in this period
  double max_one_polarity_ratio = 0.5;  // one-polarity / blinking pixels above this: moving or noisy
  int median_ksize = 3;
  double still_iou = 0.9;           // consecutive masks at least this alike (IoU) form a run
  double still_iou_strict = 0.97;   // a run keeps the frames this alike to its majority mask
  int max_misses = 3;               // disagreeing or unusable periods in a row a run tolerates
  int64_t min_still_us = 200000;    // shorter still runs are not used
  int64_t edge_margin_us = 50000;   // RGB frames this close to a still interval's ends are not used
  int64_t rgb_time_offset_us = 0;   // added to RGB timestamps to put them on the event clock
  int rgb_candidates = 2;           // RGB frames tried per still interval, nearest its middle first
  // Also refine each pose's event corners on its latency image at every lead
  // (PosePair::event_by_lead, blink_latency.h); for an event camera calibrated alone.
  bool latency_corners = false;
};

struct BlinkFrame {
  int64_t t0_us = 0, t1_us = 0;
  cv::Mat mask;                     // CV_8U, 255 where both polarities fired
  int blinking = 0, one_polarity = 0;
  bool usable = false;              // enough blinking pixels and few one-polarity ones
};

// One frame per period over the span.
std::vector<BlinkFrame> BlinkFrames(const EventSpan& events, int width, int height, const BlinkOptions& options,
                                    const Progress& progress = Progress());

struct StillInterval {
  int64_t t0_us = 0, t1_us = 0;
  std::vector<size_t> frames;       // indices into the blink frames
};

// Runs of usable frames whose consecutive masks have IoU >= still_iou (up to
// max_misses others in a row tolerated), cut to the frames that agree with the
// run's majority mask (IoU >= still_iou_strict).
std::vector<StillInterval> StillIntervals(const std::vector<BlinkFrame>& frames, const BlinkOptions& options);

// The view of a still interval: board squares dark on white (the inverted majority mask).
cv::Mat EventViewImage(const std::vector<BlinkFrame>& frames, const StillInterval& still, int median_ksize);

struct PosePair {
  StillInterval still;
  CornerView event, rgb;            // rgb.found false when no RGB frame of the interval shows the board
  int64_t rgb_t_us = -1;
  int64_t rgb_frame = -1;           // index of the RGB frame in its source (-1: none)
  int64_t rgb_time_offset_us = 0;   // the offset the RGB frames were paired with (BlinkOptions)
  cv::Mat event_image;              // the event view the corners were found in (EventViewImage)
  // The event corners refined on the pose's latency image, one per LatencyLeads()
  // (BlinkOptions::latency_corners; empty when not asked or when no lead refined them).
  std::vector<CornerView> event_by_lead;
};

// Views of every still interval: the event view and the sharpest RGB frame with the board.
// `blink_out`, if given, receives the flash periods' frames (for EstimateRgbTimeOffset).
Result<std::vector<PosePair>> ExtractPosePairs(const EventSpan& events, int width, int height, io::FrameSource* frames,
                                               const CheckerboardOptions& board, const BlinkOptions& options,
                                               Detector detector, const Progress& progress = Progress(),
                                               std::vector<BlinkFrame>* blink_out = nullptr);

}  // namespace saccade::calib
