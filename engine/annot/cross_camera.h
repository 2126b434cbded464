// An annotation's box in the other camera of the rig: the box outline through
// the event camera's rays to a plane at an assumed depth, then into the other
// camera (detect::TransferBox), in either direction.
#pragma once

#include <optional>
#include <string>

#include "engine/annot/annotation.h"
#include "engine/core/rig.h"

namespace saccade::annot {

// `from` and `to` are "event" or "rgb"; depth_m <= 0 means a plane at infinity.
// nullopt when the box does not land in the other image.
std::optional<Rect> DeriveBox(const Rect& box, const std::string& from, const std::string& to, const Rig& rig,
                              double depth_m = 10.0);

// A copy of `obj` on the other camera: every keyframe's box derived (keyframes
// whose box leaves the other image are dropped); nullopt when none lands.
std::optional<Object> DeriveObject(const Object& obj, const Rig& rig, int64_t new_id, double depth_m = 10.0);

}  // namespace saccade::annot
