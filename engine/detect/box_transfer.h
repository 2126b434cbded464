// Event-camera boxes in the RGB image, through the rig (paper 001's Eqs. 3-6:
// pixels to rays of the event camera, to 3-D at an assumed depth, through the
// extrinsics, into the RGB camera). Without depth, a plane at a given depth
// stands in for the scene; at infinity only the rotation between the cameras
// matters (the homography at infinity).
#pragma once

#include <optional>
#include <opencv2/core.hpp>

#include "engine/core/rig.h"

namespace saccade::detect {

struct BoxTransfer {
  bool at_infinity = false;
  double depth_m = 10.0;    // the plane's depth in the event camera (when not at infinity)
  double padding_px = 0.0;  // added on every side in the RGB image (paper 001: 100)
};

// One event-camera pixel in the RGB image (nullopt: behind either camera).
std::optional<Eigen::Vector2d> TransferPoint(const Eigen::Vector2d& event_px, const Rig& rig, const BoxTransfer& t = {});

// Samples the box's outline (8 points per side), maps each point, and returns
// the bounding box of those in front of the RGB camera, padded and clipped to
// its image; nullopt when none lands in it.
std::optional<cv::Rect2d> TransferBox(const cv::Rect2d& event_box, const Rig& rig, const BoxTransfer& t = {});

}  // namespace saccade::detect
