#include "engine/sim/scenario.h"

#include <algorithm>
#include <cmath>

#include "engine/sim/scenarios.h"

namespace saccade::sim {

const std::vector<std::unique_ptr<Scenario>>& Scenarios() {
  static const std::vector<std::unique_ptr<Scenario>> all = [] {
    std::vector<std::unique_ptr<Scenario>> v;
    v.push_back(MakeForwardCollision());
    v.push_back(MakeSlider());
    v.push_back(MakeCalibrationRig());
    v.push_back(MakeCarPark());
    v.push_back(MakeDroneObstacle());
    v.push_back(MakeVentralLanding());
    return v;
  }();
  return all;
}

const Scenario* FindScenario(const std::string& name) {
  for (const auto& s : Scenarios())
    if (s->name() == name) return s.get();
  return nullptr;
}

std::vector<ScenarioOption> CommonScenarioOptions() {
  std::vector<ScenarioOption> o = {
      {"scale", "1", "resolution factor of both cameras (0.25 .. 1; focal lengths scale with it)"},
      {"rgb", "true", "write RGB frames"},
  };
  const auto& f = EventSimOptions::Fields();
  const EventSimOptions d;
  for (size_t i = 0; i < f.size(); ++i) o.push_back({f.info(i).name, f.get(d, i).dump(), f.info(i).help});
  return o;
}

double OptionNumber(const ScenarioParams& p, const std::string& key, double fallback) {
  auto it = p.options.find(key);
  if (it == p.options.end()) return fallback;
  return std::stod(it->second);
}

bool OptionBool(const ScenarioParams& p, const std::string& key, bool fallback) {
  auto it = p.options.find(key);
  if (it == p.options.end()) return fallback;
  return it->second == "true" || it->second == "1" || it->second == "yes" || it->second == "on";
}

Status ValidateOptions(const Scenario& s, const ScenarioParams& p) {
  std::vector<ScenarioOption> known = s.options();
  for (const auto& c : CommonScenarioOptions()) known.push_back(c);
  for (const auto& [k, v] : p.options) {
    const ScenarioOption* found = nullptr;
    for (const auto& o : known)
      if (o.key == k) found = &o;
    if (!found) {
      std::string names;
      for (const auto& o : known) names += (names.empty() ? "" : ", ") + o.key;
      return Status::InvalidArgument("scenario " + s.name() + " has no option '" + k + "'; options: " + names);
    }
    const bool boolean = found->default_value == "true" || found->default_value == "false";
    if (!found->choices.empty()) {
      if (std::find(found->choices.begin(), found->choices.end(), v) == found->choices.end()) {
        std::string list;
        for (const auto& c : found->choices) list += (list.empty() ? "" : ", ") + c;
        return Status::InvalidArgument("option " + k + "=" + v + " must be one of " + list);
      }
    } else if (boolean) {
      if (v != "true" && v != "false" && v != "1" && v != "0" && v != "yes" && v != "no" && v != "on" && v != "off")
        return Status::InvalidArgument("option " + k + "=" + v + " must be true or false");
    } else {
      char* end = nullptr;
      std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0') return Status::InvalidArgument("option " + k + "=" + v + " must be a number");
    }
  }
  if (p.duration_s < 0 || p.duration_s > 3600) return Status::InvalidArgument("--duration-s must be in (0, 3600]");
  const double scale = OptionNumber(p, "scale", 1.0);
  if (!(scale >= 0.1 && scale <= 1.0)) return Status::InvalidArgument("option scale must be in [0.1, 1]");
  return Status::Ok();
}

namespace {
CameraModel Scaled(const CameraModel& c, double s) {
  if (s == 1.0) return c;
  const int w = std::max(16, static_cast<int>(std::lround(c.width() * s)));
  const int h = std::max(16, static_cast<int>(std::lround(c.height() * s)));
  // Pixel centres: x' = (x + 0.5) s - 0.5.
  return CameraModel(w, h, c.fx() * s, c.fy() * s, (c.cx() + 0.5) * s - 0.5, (c.cy() + 0.5) * s - 0.5,
                     c.distortion_model(), c.distortion_coeffs());
}
}  // namespace

Status ApplyCommonOptions(const ScenarioParams& p, ScenarioSpec* spec) {
  const double scale = OptionNumber(p, "scale", 1.0);
  spec->rig.event_camera = Scaled(spec->rig.event_camera, scale);
  spec->rig.rgb_camera = Scaled(spec->rig.rgb_camera, scale);
  spec->rgb = OptionBool(p, "rgb", spec->rgb);
  const auto& f = EventSimOptions::Fields();
  for (const auto& [k, v] : p.options) {
    const int i = f.find(k);
    if (i < 0) continue;
    nlohmann::json value = f.info(static_cast<size_t>(i)).kind == OptionKind::kInt
                               ? nlohmann::json(std::stoll(v))
                               : nlohmann::json(std::stod(v));
    SACCADE_RETURN_IF_ERROR(f.set(&spec->events, static_cast<size_t>(i), value));
  }
  return spec->events.Check();
}

}  // namespace saccade::sim
