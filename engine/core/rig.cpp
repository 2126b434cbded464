#include "engine/core/json_file.h"
#include "engine/core/rig.h"

#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "engine/core/atomic_file.h"

namespace saccade {

nlohmann::json RigToJson(const Rig& rig) {
  nlohmann::json r = nlohmann::json::array(), t = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) r.push_back(rig.rgb_from_event.rotation(i, k));
  for (int i = 0; i < 3; ++i) t.push_back(rig.rgb_from_event.translation[i]);
  if (!rig.has_rgb()) return nlohmann::json{{"event_camera", rig.event_camera}};
  return nlohmann::json{{"event_camera", rig.event_camera},
                        {"rgb_camera", rig.rgb_camera},
                        {"rgb_from_event", {{"R", r}, {"t", t}}},
                        {"rgb_time_offset_us", rig.rgb_time_offset_us},
                        {"convention", "x_rgb = R * x_event + t, metres"}};
}

Result<Rig> RigFromJson(const nlohmann::json& j) {
  try {
    Rig rig;
    if (!j.contains("event_camera")) return Status::BadInput("rig: missing 'event_camera'");
    auto ev = CameraModelFromJson(j.at("event_camera"));
    if (!ev.ok()) return ev.status().WithContext("rig event_camera");
    if (!j.contains("rgb_camera") && !j.contains("rgb_from_event")) {  // an event camera alone
      rig.event_camera = *ev;
      return rig;
    }
    for (const char* k : {"rgb_camera", "rgb_from_event"})
      if (!j.contains(k)) return Status::BadInput(std::string("rig: missing '") + k + "'");
    auto rgb = CameraModelFromJson(j.at("rgb_camera"));
    if (!rgb.ok()) return rgb.status().WithContext("rig rgb_camera");
    rig.event_camera = *ev;
    rig.rgb_camera = *rgb;
    const auto r = j.at("rgb_from_event").at("R").get<std::vector<double>>();
    const auto t = j.at("rgb_from_event").at("t").get<std::vector<double>>();
    if (r.size() != 9 || t.size() != 3) return Status::BadInput("rig: rgb_from_event needs R (9 numbers) and t (3)");
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) rig.rgb_from_event.rotation(i, k) = r[3 * i + k];
      rig.rgb_from_event.translation[i] = t[i];
    }
    const Eigen::Matrix3d& R = rig.rgb_from_event.rotation;
    if (!(R * R.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0)
      return Status::BadInput("rig: rgb_from_event.R is not a rotation");
    rig.rgb_time_offset_us = j.value("rgb_time_offset_us", int64_t{0});
    return rig;
  } catch (const nlohmann::json::exception& e) {
    return Status::BadInput(std::string("rig: ") + e.what());
  }
}

Status WriteRigJson(const std::string& path, const Rig& rig) {
  return WriteFileAtomically(path, DumpJson(RigToJson(rig), 2) + "\n");
}

Result<Rig> ReadRigJson(const std::string& path) {
  std::ifstream f(path);
  if (!f) return Status::NotFound(path + ": cannot open rig file");
  try {
    auto r = RigFromJson(nlohmann::json::parse(f));
    if (!r.ok()) return r.status().WithContext(path);
    return r;
  } catch (const nlohmann::json::exception& e) {
    return Status::BadInput(path + ": " + e.what());
  }
}

}  // namespace saccade
