// A rig: an event camera and an RGB camera with the transform between them.
// Convention (written once): rgb_from_event maps a point in the event camera's
// frame to the RGB camera's frame, x_rgb = R * x_event + t, t in metres.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "engine/core/camera_model.h"
#include "engine/core/status.h"

namespace saccade {

struct Rig {
  CameraModel event_camera;
  CameraModel rgb_camera;
  RigidTransform rgb_from_event;
  int64_t rgb_time_offset_us = 0;  // add to RGB timestamps to put them on the event clock
  // False for an event camera calibrated alone (its file has no rgb_camera).
  bool has_rgb() const { return rgb_camera.width() > 0; }
};

// {"event_camera": {...}, "rgb_camera": {...}, "rgb_from_event": {"R": [9], "t": [3]},
//  "rgb_time_offset_us": 0}; an event camera alone is {"event_camera": {...}}.
nlohmann::json RigToJson(const Rig& rig);
Result<Rig> RigFromJson(const nlohmann::json& j);
Status WriteRigJson(const std::string& path, const Rig& rig);
Result<Rig> ReadRigJson(const std::string& path);

}  // namespace saccade
