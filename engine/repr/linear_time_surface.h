// Linear time surface (paper 000, sec. 3): per pixel, the signed time t - t_ref
// (seconds) of the event closest in time to t_ref; no decay, hence "linear".
// Pixels without an event hold +T/2 (T: the window's span), as the authors' code
// does, and an exact 0 is stored as 1e-10 so that it stays distinguishable.
// The smoothing chain is the authors': median 3x3, bilateral, Gaussian sigma 1.
#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include "engine/motion/pixel_event_index.h"
#include "engine/motion/window_events.h"

namespace saccade::repr {

enum class PolaritySelect { kOn, kOff, kBoth };

struct LtsOptions {
  PolaritySelect polarity = PolaritySelect::kOff;  // the paper uses the negative polarity
  bool smooth = true;
  int bilateral_diameter = 5;
  double bilateral_sigma_time_s = 0.1;   // MATLAB imbilatfilt's default degree of smoothing
  double bilateral_sigma_space_px = 1.0;
  double gaussian_sigma_px = 1.0;
};

struct LinearTimeSurface {
  motion::PixelRoi roi;   // pixel (0, 0) of the images is (roi.x0, roi.y0)
  double empty_value = 0; // +T/2
  cv::Mat raw;            // CV_32F
  cv::Mat count;          // CV_32S: events of the selected polarity per pixel
  cv::Mat smoothed;       // CV_32F (empty when not smoothed)

  const cv::Mat& surface() const { return smoothed.empty() ? raw : smoothed; }
};

// Events are placed at their nearest undistorted pixel; those outside the ROI are ignored.
LinearTimeSurface BuildLinearTimeSurface(const motion::WindowEvents& events, const motion::PixelRoi& roi,
                                         const LtsOptions& options = {});
// BuildLinearTimeSurface with the pixel index, into *s and *index, reusing their
// memory when the region's size is unchanged (per-window estimators).
void BuildLinearTimeSurfaceInto(const motion::WindowEvents& events, const motion::PixelRoi& roi,
                                const LtsOptions& options, LinearTimeSurface* s,
                                std::optional<motion::PixelEventIndex>* index);
// The smoothing chain on s->raw into s->smoothed (nothing unless options.smooth).
void SmoothLinearTimeSurface(LinearTimeSurface* s, const LtsOptions& options);
// The same surface, and the events bucketed by pixel (for plane fits) in *index,
// from the one pass that buckets them.
LinearTimeSurface BuildLinearTimeSurface(const motion::WindowEvents& events, const motion::PixelRoi& roi,
                                         const LtsOptions& options, std::optional<motion::PixelEventIndex>* index);

// The smoothed OFF-polarity surface of a window over the whole sensor (ideal
// camera, t_ref at the window's midpoint), for display: blue where the edge
// passed before t_ref, red after, white at t_ref, dark where the smoothed
// surface holds the empty value (no OFF event nearby).
cv::Mat LinearTimeSurfaceImage(const EventSpan& window, int width, int height);

}  // namespace saccade::repr
