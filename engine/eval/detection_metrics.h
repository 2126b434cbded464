// Paper 002's detection metrics: the relative contrast chi of an event image
// (its Section 5.2.2, after FAST) and the accuracy NOD / NOR (Section 5.2.3).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "engine/detect/obstacle.h"
#include "engine/io/boxes.h"

namespace saccade::eval {

// A detection "detects the moving obstacle" when its centre lies inside the
// GT box or its IoU with the box is at least 0.5.
bool DetectsObstacle(const cv::Rect2d& detection, const cv::Rect2d& gt_box);

// Scores obstacle-detector windows against GT boxes of the event camera. The
// obstacle of a window is the union of its GT boxes over the window (within
// gt_tol_us of its ends): the region it swept, which is what the event image
// shows and what a label drawn on that image would cover. A window "has the
// obstacle" when it has such boxes; NOR counts those windows in which the
// detector ran, NOD those whose detection detects the obstacle; chi is taken
// over the windows with the obstacle whose image was kept.
struct ObstacleScore {
  size_t windows = 0, with_obstacle = 0;
  size_t nor = 0, nod = 0;
  size_t false_alarms = 0;  // detections in windows without the obstacle
  double accuracy = 0;      // nod / nor (0 when nor = 0)
  size_t chi_count = 0;
  double chi_min = 0, chi_mean = 0, chi_max = 0;
  double mean_iou = 0;      // over the NOD windows
  std::vector<double> chi_per_window;  // parallel to the windows; NaN where there is none
};
ObstacleScore ScoreObstacleWindows(const std::vector<detect::ObstacleWindow>& windows, const std::vector<io::Box>& gt,
                                   int64_t gt_tol_us = 1000);

}  // namespace saccade::eval
