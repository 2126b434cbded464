#include "engine/annot/saccade_json.h"

#include <fmt/format.h>

#include "engine/core/json_file.h"

namespace saccade::annot {

using nlohmann::json;

namespace {

json ValuesJson(const AttributeValues& v) {
  json j = json::object();
  for (const auto& [k, s] : v) j[k] = s;
  return j;
}

}  // namespace

json ToJson(const std::vector<Label>& labels) {
  json out = json::array();
  for (const auto& l : labels) {
    json attrs = json::array();
    for (const auto& a : l.attributes)
      attrs.push_back({{"name", a.name}, {"type", AttrTypeName(a.type)}, {"mutable", a.is_mutable},
                       {"values", a.values}, {"default", a.default_value}});
    out.push_back({{"name", l.name}, {"color", l.color}, {"attributes", attrs}});
  }
  return out;
}

json ToJson(const std::vector<CameraInfo>& cameras) {
  json out = json::array();
  for (const auto& c : cameras)
    out.push_back({{"name", c.name}, {"width", c.width}, {"height", c.height}, {"frame_times_us", c.frame_times_us}});
  return out;
}

json ToJson(const Object& o) {
  json kfs = json::array();
  for (const auto& k : o.keyframes) {
    json kj = {{"t_us", k.t_us}, {"box", {k.box.x, k.box.y, k.box.w, k.box.h}}};
    if (k.outside) kj["outside"] = true;
    if (k.occluded) kj["occluded"] = true;
    if (!k.attributes.empty()) kj["attributes"] = ValuesJson(k.attributes);
    kfs.push_back(std::move(kj));
  }
  json j = {{"id", o.id},         {"label", o.label},         {"camera", o.camera},
            {"kind", o.kind == ObjectKind::kShape ? "shape" : "track"}, {"keyframes", kfs},
            {"source", o.source}, {"z_order", o.z_order}};
  if (!o.attributes.empty()) j["attributes"] = ValuesJson(o.attributes);
  if (o.locked) j["locked"] = true;
  if (o.hidden) j["hidden"] = true;
  return j;
}

json ToJson(const Annotations& a) {
  json objects = json::array();
  for (const auto& o : a.objects) objects.push_back(ToJson(o));
  return {{"format", kSaccadeFormatTag}, {"version", 1}, {"labels", ToJson(a.labels)},
          {"cameras", ToJson(a.cameras)}, {"objects", objects}};
}

namespace {

// Typed access that names the element on failure.
struct Field {
  const json& parent;
  std::string where;

  Status missing(const char* key) const { return Status::BadInput(fmt::format("{}: '{}' is missing", where, key)); }
  Status wrong(const char* key, const char* what) const {
    return Status::BadInput(fmt::format("{}.{}: expected {}", where, key, what));
  }
  template <class T>
  Status get(const char* key, T* out, const char* what, bool required) const {
    auto it = parent.find(key);
    if (it == parent.end()) return required ? missing(key) : Status::Ok();
    if constexpr (std::is_same_v<T, std::string>) {
      if (!it->is_string()) return wrong(key, what);
    } else if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean()) return wrong(key, what);
    } else if constexpr (std::is_integral_v<T>) {
      if (!it->is_number_integer()) return wrong(key, what);
    } else {
      if (!it->is_number()) return wrong(key, what);
    }
    *out = it->template get<T>();
    return Status::Ok();
  }
};

Status ValuesFromJson(const json& j, const std::string& where, AttributeValues* out) {
  if (!j.is_object()) return Status::BadInput(where + ": expected an object of attribute values");
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!it->is_string()) return Status::BadInput(fmt::format("{}.{}: expected a string", where, it.key()));
    (*out)[it.key()] = it->get<std::string>();
  }
  return Status::Ok();
}

Status KeyframeFromJson(const json& j, const std::string& where, Keyframe* k) {
  if (!j.is_object()) return Status::BadInput(where + ": expected an object");
  Field f{j, where};
  SACCADE_RETURN_IF_ERROR(f.get("t_us", &k->t_us, "an integer time in microseconds", true));
  auto b = j.find("box");
  if (b == j.end()) return f.missing("box");
  if (!b->is_array() || b->size() != 4) return f.wrong("box", "4 numbers [x, y, w, h]");
  for (const auto& v : *b)
    if (!v.is_number()) return f.wrong("box", "4 numbers [x, y, w, h]");
  k->box = {(*b)[0].get<double>(), (*b)[1].get<double>(), (*b)[2].get<double>(), (*b)[3].get<double>()};
  SACCADE_RETURN_IF_ERROR(f.get("outside", &k->outside, "true or false", false));
  SACCADE_RETURN_IF_ERROR(f.get("occluded", &k->occluded, "true or false", false));
  if (auto a = j.find("attributes"); a != j.end()) SACCADE_RETURN_IF_ERROR(ValuesFromJson(*a, where + ".attributes", &k->attributes));
  return Status::Ok();
}

}  // namespace

Result<Object> ObjectFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) return Status::BadInput(where + ": expected an object");
  Object o;
  Field f{j, where};
  SACCADE_RETURN_IF_ERROR(f.get("id", &o.id, "an integer", true));
  SACCADE_RETURN_IF_ERROR(f.get("label", &o.label, "a string", true));
  SACCADE_RETURN_IF_ERROR(f.get("camera", &o.camera, "a string", false));
  std::string kind = "track";
  SACCADE_RETURN_IF_ERROR(f.get("kind", &kind, "\"track\" or \"shape\"", false));
  if (kind != "track" && kind != "shape") return f.wrong("kind", "\"track\" or \"shape\"");
  o.kind = kind == "shape" ? ObjectKind::kShape : ObjectKind::kTrack;
  SACCADE_RETURN_IF_ERROR(f.get("source", &o.source, "a string", false));
  SACCADE_RETURN_IF_ERROR(f.get("z_order", &o.z_order, "an integer", false));
  SACCADE_RETURN_IF_ERROR(f.get("locked", &o.locked, "true or false", false));
  SACCADE_RETURN_IF_ERROR(f.get("hidden", &o.hidden, "true or false", false));
  if (auto a = j.find("attributes"); a != j.end()) SACCADE_RETURN_IF_ERROR(ValuesFromJson(*a, where + ".attributes", &o.attributes));
  auto kfs = j.find("keyframes");
  if (kfs == j.end()) return f.missing("keyframes");
  if (!kfs->is_array()) return f.wrong("keyframes", "an array");
  for (size_t i = 0; i < kfs->size(); ++i) {
    Keyframe k;
    SACCADE_RETURN_IF_ERROR(KeyframeFromJson((*kfs)[i], fmt::format("{}.keyframes[{}]", where, i), &k));
    o.keyframes.push_back(std::move(k));
  }
  return o;
}

Result<std::vector<Label>> LabelsFromJson(const json& j, const std::string& where) {
  if (!j.is_array()) return Status::BadInput(where + ": expected an array of labels");
  std::vector<Label> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string w = fmt::format("{}[{}]", where, i);
    if (!j[i].is_object()) return Status::BadInput(w + ": expected an object");
    Label l;
    Field f{j[i], w};
    SACCADE_RETURN_IF_ERROR(f.get("name", &l.name, "a string", true));
    SACCADE_RETURN_IF_ERROR(f.get("color", &l.color, "a string", false));
    if (l.color.empty()) l.color = DefaultLabelColor(i);
    auto attrs = j[i].find("attributes");
    if (attrs != j[i].end()) {
      if (!attrs->is_array()) return f.wrong("attributes", "an array");
      for (size_t k = 0; k < attrs->size(); ++k) {
        const std::string aw = fmt::format("{}.attributes[{}]", w, k);
        const json& aj = (*attrs)[k];
        if (!aj.is_object()) return Status::BadInput(aw + ": expected an object");
        AttributeSpec a;
        Field af{aj, aw};
        SACCADE_RETURN_IF_ERROR(af.get("name", &a.name, "a string", true));
        std::string type = "text";
        SACCADE_RETURN_IF_ERROR(af.get("type", &type, "a string", false));
        auto t = ParseAttrType(type);
        if (!t) return af.wrong("type", "select, radio, checkbox, number or text");
        a.type = *t;
        SACCADE_RETURN_IF_ERROR(af.get("mutable", &a.is_mutable, "true or false", false));
        SACCADE_RETURN_IF_ERROR(af.get("default", &a.default_value, "a string", false));
        if (auto v = aj.find("values"); v != aj.end()) {
          if (!v->is_array()) return af.wrong("values", "an array of strings");
          for (const auto& s : *v) {
            if (!s.is_string()) return af.wrong("values", "an array of strings");
            a.values.push_back(s.get<std::string>());
          }
        }
        l.attributes.push_back(std::move(a));
      }
    }
    out.push_back(std::move(l));
  }
  return out;
}

Result<std::vector<CameraInfo>> CamerasFromJson(const json& j, const std::string& where) {
  if (!j.is_array()) return Status::BadInput(where + ": expected an array of cameras");
  std::vector<CameraInfo> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string w = fmt::format("{}[{}]", where, i);
    if (!j[i].is_object()) return Status::BadInput(w + ": expected an object");
    CameraInfo c;
    Field f{j[i], w};
    SACCADE_RETURN_IF_ERROR(f.get("name", &c.name, "a string", true));
    SACCADE_RETURN_IF_ERROR(f.get("width", &c.width, "an integer", false));
    SACCADE_RETURN_IF_ERROR(f.get("height", &c.height, "an integer", false));
    if (auto t = j[i].find("frame_times_us"); t != j[i].end()) {
      if (!t->is_array()) return f.wrong("frame_times_us", "an array of integers");
      for (size_t k = 0; k < t->size(); ++k) {
        if (!(*t)[k].is_number_integer())
          return Status::BadInput(fmt::format("{}.frame_times_us[{}]: expected an integer", w, k));
        c.frame_times_us.push_back((*t)[k].get<int64_t>());
        if (k > 0 && c.frame_times_us[k] <= c.frame_times_us[k - 1])
          return Status::BadInput(fmt::format("{}.frame_times_us[{}]: times must increase", w, k));
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

Result<Annotations> AnnotationsFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) return Status::BadInput(where + ": expected a JSON object");
  if (JsonValueOr<std::string>(j, "format", "") != kSaccadeFormatTag)
    return Status::BadInput(fmt::format("{}: 'format' is not \"{}\"", where, kSaccadeFormatTag));
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    return Status::Unsupported(where + ": only version 1 of the annotation format is known");
  Annotations a;
  if (auto l = j.find("labels"); l != j.end()) {
    auto labels = LabelsFromJson(*l, where + ": labels");
    if (!labels.ok()) return labels.status();
    a.labels = std::move(labels).value();
  }
  if (auto c = j.find("cameras"); c != j.end()) {
    auto cams = CamerasFromJson(*c, where + ": cameras");
    if (!cams.ok()) return cams.status();
    a.cameras = std::move(cams).value();
  }
  auto objs = j.find("objects");
  if (objs != j.end()) {
    if (!objs->is_array()) return Status::BadInput(where + ": objects: expected an array");
    for (size_t i = 0; i < objs->size(); ++i) {
      auto o = ObjectFromJson((*objs)[i], fmt::format("{}: objects[{}]", where, i));
      if (!o.ok()) return o.status();
      a.objects.push_back(std::move(o).value());
    }
  }
  return a;
}

std::string FormatSaccadeJson(const Annotations& a) {
  // The format tag first, so that a reader sees what the file is from its first bytes.
  const json j = ToJson(a);
  nlohmann::ordered_json o;
  for (const char* key : {"format", "version", "labels", "cameras", "objects"})
    o[key] = nlohmann::ordered_json::parse(DumpJson(j[key]));
  return DumpJson(o, 2) + "\n";
}

Result<Annotations> ReadSaccadeJson(const std::string& path) {
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  auto a = AnnotationsFromJson(*j, path);
  if (!a.ok()) return a.status();
  SACCADE_RETURN_IF_ERROR(CheckValid(*a, path));
  return a;
}

}  // namespace saccade::annot
