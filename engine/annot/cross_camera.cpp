#include "engine/annot/cross_camera.h"

#include "engine/detect/box_transfer.h"

namespace saccade::annot {

std::optional<Rect> DeriveBox(const Rect& box, const std::string& from, const std::string& to, const Rig& rig,
                              double depth_m) {
  if (from == to) return box;
  Rig r = rig;
  if (from == "rgb") {
    // The same transfer with the cameras' roles swapped.
    r.event_camera = rig.rgb_camera;
    r.rgb_camera = rig.event_camera;
    r.rgb_from_event = rig.rgb_from_event.inverse();
  }
  detect::BoxTransfer t;
  t.at_infinity = depth_m <= 0;
  t.depth_m = depth_m;
  auto b = detect::TransferBox(cv::Rect2d(box.x, box.y, box.w, box.h), r, t);
  if (!b || b->width <= 0 || b->height <= 0) return std::nullopt;
  return Rect{b->x, b->y, b->width, b->height};
}

std::optional<Object> DeriveObject(const Object& obj, const Rig& rig, int64_t new_id, double depth_m) {
  Object out = obj;
  out.id = new_id;
  out.camera = obj.camera == "rgb" ? "event" : "rgb";
  out.keyframes.clear();
  for (const auto& k : obj.keyframes) {
    Keyframe nk = k;
    if (auto b = DeriveBox(k.box, obj.camera, out.camera, rig, depth_m)) nk.box = *b;
    else if (!k.outside) continue;
    out.keyframes.push_back(nk);
  }
  while (!out.keyframes.empty() && out.keyframes.front().outside) out.keyframes.erase(out.keyframes.begin());
  if (out.keyframes.empty()) return std::nullopt;
  return out;
}

}  // namespace saccade::annot
