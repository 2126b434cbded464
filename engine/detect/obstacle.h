// Paper 002's low-latency obstacle detector, and its two baselines in the same
// framework:
//  - mreq (the paper): adaptive time window, rotation + translation ego-motion
//    compensation, Most Recent Event Queue image (K newest timestamps per
//    pixel, bilinear 4-neighbour update), min-max normalisation, mean
//    threshold, mean filter, morphological opening, Algorithm 1 (iterative
//    moments ROI);
//  - fast: the same without the queue (the mean-timestamp "time image" of all
//    compensated events), on fixed windows;
//  - falanga: rotation-only compensation, time image, mean threshold, DBSCAN
//    of the remaining pixels (the largest cluster), on fixed windows.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/camera_model.h"
#include "engine/core/event_span.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/detect/dbscan.h"
#include "engine/detect/ego_motion.h"

namespace saccade::detect {

enum class ObstacleMethod { kMreq, kFast, kFalanga };
const char* ObstacleMethodName(ObstacleMethod m);  // "mreq", "fast", "falanga"
Result<ObstacleMethod> ParseObstacleMethod(const std::string& name);

struct AdaptiveWindow {
  int64_t dt_min_us = 5000;
  int64_t dt_max_us = 40000;
  int64_t dt_s_us = 1000;  // pre-evaluation window whose event count is C
  double n = 60;           // N: the count in dt_s that signals an obstacle
};

// Paper 002 Section 3.1: after a detection, dt_i = max(N / max(C, N) * dt_{i-1}, dt_min);
// otherwise dt_i = min(N / min(C, N) * dt_min, dt_max) (dt_max when C = 0).
int64_t NextWindowUs(const AdaptiveWindow& p, bool detected_before, double c, int64_t previous_us);

struct ObstacleParams {
  ObstacleMethod method = ObstacleMethod::kMreq;
  AdaptiveWindow window;
  int64_t fixed_window_us = 10000;  // fast and falanga, and mreq with adaptive = false
  bool adaptive = true;             // mreq only
  int queue_k = 4;                  // K
  int mean_filter = 5;              // w = h, odd
  int opening = 3;                  // m = n of the structuring element
  int moment_iterations = 8;        // N of Algorithm 1
  double min_roi_area_px = 36;      // stop condition (iii)
  size_t min_events = 30;           // stop condition (ii): too few events to detect anything
  // Stop condition (i), no moving object, made concrete: no detection when the
  // ROI's peak stands less than this above the rest of the image, relative to
  // the peak (the relative contrast of the ROI itself; 0 = off, as the paper).
  double min_contrast = 0.2;
  DbscanParams dbscan{4.0, 8};      // falanga's clustering of the thresholded pixels
};

// The event images, exposed for display and tests. Both are CV_32F with
// timestamps relative to t0 (+1 us, so that 0 means "no event").
// MREQ: the mean of each pixel's queue of the K newest timestamps (empty slots 0).
// `active`, when given, receives the bounding box of the pixels touched (the
// image is zero outside it).
void MreqImage(const std::vector<WarpedEvent>& events, int width, int height, int k, int64_t t0, cv::Mat* out,
               std::vector<uint8_t>* count_workspace, cv::Rect* active = nullptr);
// Time image: the mean timestamp of the events at each pixel (bilinear 4-neighbour too).
void TimeImage(const std::vector<WarpedEvent>& events, int width, int height, int64_t t0, cv::Mat* out,
               cv::Mat* count_workspace, cv::Rect* active = nullptr);
// The MREQ image of a window as the workstation shows it: the events as they
// are (no ego-motion compensation), the K-queue mean min-max normalised to
// 8 bits, drawn as a heat image over black (BGR).
cv::Mat MreqDisplayImage(const EventSpan& window, int width, int height, int k);

// Min-max normalisation and the mean threshold: N where N >= mean(N), else 0,
// as CV_8U (N scaled to 0..255, the range the paper's last step normalises to;
// 8-bit images also make the filters several times faster). With `active` (the
// image being zero outside it) only that part is computed. `out` is reused
// when it has the size already (no allocation per window).
void NormaliseAndThreshold(const cv::Mat& t, cv::Rect active, cv::Mat* out);

// Buffers of the filters, kept between windows.
struct FilterWorkspace {
  cv::Mat blurred, opened;
  std::vector<uint16_t> columns;
};
// Mean filter, opening, and normalisation to [0, 255] (CV_8U in, CV_8U out);
// with `active`, only its neighbourhood (the filters' reach) is computed, the
// rest being zero.
void Denoise(const cv::Mat& thresholded, int mean_filter, int opening, cv::Rect active, FilterWorkspace* ws, cv::Mat* out);
// Relative contrast of a region: (max inside - max outside) / max inside, on a
// single-channel image (paper 002's chi, after FAST); NaN when the region holds
// no positive value. The detector's "no moving object" test uses it on its own
// ROI, the scoring on the GT box.
double RoiContrast(const cv::Mat& image, const cv::Rect2d& roi);
// Algorithm 1 from the ROI centred on the maximum with half the image's size;
// empty when the moments vanish or the ROI is smaller than min_area. CV_8U or CV_32F.
std::optional<cv::Rect2d> MomentsRoi(const cv::Mat& image, int iterations, double min_area);

struct ObstacleWindow {
  int64_t t0_us = 0, t1_us = 0;  // the window [t0, t1)
  size_t events = 0;
  bool ran = false;              // enough events to run the detector (NOR counts these)
  std::optional<cv::Rect2d> box;
  cv::Mat image;                 // the final event image (CV_8U), when kept
  // Per stage; total = compensation + image + filters + detect. depth_ms is the
  // re-projection of a new depth frame, which happens once per depth frame.
  double compensation_ms = 0, image_ms = 0, filter_ms = 0, detect_ms = 0, total_ms = 0, depth_ms = 0;
};

struct ObstacleInputs {
  EventSpan events;
  CameraModel camera;                               // the event camera (distortion ignored, as the paper)
  const std::vector<io::ImuSample>* imu = nullptr;  // rotation compensation (none: no rotation)
  const std::vector<io::OdometrySample>* odometry = nullptr;
  EventFrameDepth* depth = nullptr;                 // translation compensation needs it
  int64_t from_us = INT64_MIN, to_us = INT64_MAX;
  bool keep_images = false;
};

Result<std::vector<ObstacleWindow>> RunObstacleDetector(const ObstacleInputs& in, const ObstacleParams& p,
                                                        const Progress& progress = Progress());

}  // namespace saccade::detect
