#include "engine/annot/annotation.h"

#include "engine/core/time_range.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <set>

namespace saccade::annot {

const char* AttrTypeName(AttrType t) {
  switch (t) {
    case AttrType::kSelect: return "select";
    case AttrType::kRadio: return "radio";
    case AttrType::kCheckbox: return "checkbox";
    case AttrType::kNumber: return "number";
    case AttrType::kText: return "text";
  }
  return "text";
}

std::optional<AttrType> ParseAttrType(const std::string& name) {
  for (AttrType t : {AttrType::kSelect, AttrType::kRadio, AttrType::kCheckbox, AttrType::kNumber, AttrType::kText})
    if (name == AttrTypeName(t)) return t;
  return std::nullopt;
}

bool AttributeSpec::operator==(const AttributeSpec& o) const {
  return name == o.name && type == o.type && is_mutable == o.is_mutable && values == o.values &&
         default_value == o.default_value;
}

const AttributeSpec* Label::attribute(const std::string& n) const {
  for (const auto& a : attributes)
    if (a.name == n) return &a;
  return nullptr;
}

bool Label::operator==(const Label& o) const {
  return name == o.name && color == o.color && attributes == o.attributes;
}

bool Keyframe::operator==(const Keyframe& o) const {
  return t_us == o.t_us && box == o.box && outside == o.outside && occluded == o.occluded &&
         attributes == o.attributes;
}

bool Object::operator==(const Object& o) const {
  return id == o.id && label == o.label && camera == o.camera && kind == o.kind && keyframes == o.keyframes &&
         attributes == o.attributes && locked == o.locked && hidden == o.hidden && z_order == o.z_order &&
         source == o.source;
}

bool CameraInfo::operator==(const CameraInfo& o) const {
  return name == o.name && width == o.width && height == o.height && frame_times_us == o.frame_times_us;
}

const Label* Annotations::label(const std::string& name) const {
  for (const auto& l : labels)
    if (l.name == name) return &l;
  return nullptr;
}

int Annotations::label_index(const std::string& name) const {
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i].name == name) return static_cast<int>(i);
  return -1;
}

const CameraInfo* Annotations::camera(const std::string& name) const {
  for (const auto& c : cameras)
    if (c.name == name) return &c;
  return nullptr;
}

CameraInfo* Annotations::camera(const std::string& name) {
  for (auto& c : cameras)
    if (c.name == name) return &c;
  return nullptr;
}

const Object* Annotations::object(int64_t id) const {
  for (const auto& o : objects)
    if (o.id == id) return &o;
  return nullptr;
}

int64_t Annotations::next_id() const {
  int64_t m = 0;
  for (const auto& o : objects) m = std::max(m, o.id);
  return SaturatingAdd(m, 1);
}

bool Annotations::operator==(const Annotations& o) const {
  return labels == o.labels && cameras == o.cameras && objects == o.objects;
}

namespace {

// Index of the last keyframe with t_us <= t, or -1.
int KeyframeAtOrBefore(const Object& obj, int64_t t) {
  auto it = std::upper_bound(obj.keyframes.begin(), obj.keyframes.end(), t,
                             [](int64_t v, const Keyframe& k) { return v < k.t_us; });
  return static_cast<int>(it - obj.keyframes.begin()) - 1;
}

BoxState StateOf(const Object& obj, const Keyframe& k) {
  BoxState s;
  s.box = k.box;
  s.occluded = k.occluded;
  s.attributes = obj.attributes;
  for (const auto& [name, v] : k.attributes) s.attributes[name] = v;
  return s;
}

}  // namespace

std::optional<BoxState> StateAt(const Object& obj, int64_t t, int64_t shape_tolerance_us) {
  if (obj.keyframes.empty()) return std::nullopt;
  if (obj.kind == ObjectKind::kShape) {
    const Keyframe& k = obj.keyframes.front();
    if (k.outside || TimeDistanceUs(t, k.t_us) > static_cast<uint64_t>(std::max<int64_t>(shape_tolerance_us, 0)))
      return std::nullopt;
    BoxState s = StateOf(obj, k);
    s.keyframe = t == k.t_us;
    return s;
  }
  const int i = KeyframeAtOrBefore(obj, t);
  if (i < 0) return std::nullopt;
  const Keyframe& k0 = obj.keyframes[static_cast<size_t>(i)];
  if (k0.outside) return std::nullopt;
  BoxState s = StateOf(obj, k0);
  s.keyframe = k0.t_us == t;
  if (s.keyframe || static_cast<size_t>(i) + 1 == obj.keyframes.size()) return s;
  const Keyframe& k1 = obj.keyframes[static_cast<size_t>(i) + 1];
  if (k1.outside) return s;
  // k0 < t < k1; the distances as unsigned, so any int64 times are defined.
  const double a = std::min(1.0, static_cast<double>(TimeDistanceUs(t, k0.t_us)) /
                                     static_cast<double>(TimeDistanceUs(k1.t_us, k0.t_us)));
  s.box.x = k0.box.x + a * (k1.box.x - k0.box.x);
  s.box.y = k0.box.y + a * (k1.box.y - k0.box.y);
  s.box.w = k0.box.w + a * (k1.box.w - k0.box.w);
  s.box.h = k0.box.h + a * (k1.box.h - k0.box.h);
  return s;
}

void SetKeyframe(Object* obj, const Keyframe& kf) {
  auto& ks = obj->keyframes;
  auto it = std::lower_bound(ks.begin(), ks.end(), kf.t_us, [](const Keyframe& k, int64_t v) { return k.t_us < v; });
  if (it != ks.end() && it->t_us == kf.t_us) *it = kf;
  else ks.insert(it, kf);
}

namespace {

// The keyframe a new one at t starts from: the state there, or the nearest
// keyframe before it (an outside one included), or the first one.
Keyframe BaseKeyframe(const Object& obj, int64_t t) {
  Keyframe k;
  k.t_us = t;
  if (obj.keyframes.empty()) return k;
  const int i = KeyframeAtOrBefore(obj, t);
  const Keyframe& near = obj.keyframes[static_cast<size_t>(std::max(i, 0))];
  k.occluded = near.occluded;
  k.attributes = near.attributes;
  k.box = near.box;
  if (auto s = StateAt(obj, t)) k.box = s->box;
  return k;
}

}  // namespace

void SetBoxAt(Object* obj, int64_t t, const Rect& box) {
  if (obj->kind == ObjectKind::kShape && !obj->keyframes.empty()) {
    obj->keyframes.front().box = box;
    return;
  }
  Keyframe k = BaseKeyframe(*obj, t);
  k.box = box;
  k.outside = false;
  SetKeyframe(obj, k);
}

void SetOutsideAt(Object* obj, int64_t t, bool outside) {
  Keyframe k = BaseKeyframe(*obj, t);
  k.outside = outside;
  SetKeyframe(obj, k);
}

bool RemoveKeyframeAt(Object* obj, int64_t t) {
  auto& ks = obj->keyframes;
  auto it = std::find_if(ks.begin(), ks.end(), [t](const Keyframe& k) { return k.t_us == t; });
  if (it == ks.end()) return false;
  ks.erase(it);
  return true;
}

void RemoveRedundantKeyframes(Object* obj, double eps) {
  if (obj->kind != ObjectKind::kTrack) return;
  auto near = [eps](const Rect& a, const Rect& b) {
    return std::abs(a.x - b.x) <= eps && std::abs(a.y - b.y) <= eps && std::abs(a.w - b.w) <= eps &&
           std::abs(a.h - b.h) <= eps;
  };
  // Removing keyframe i changes the track only between its neighbours, where
  // it is piecewise linear (or holding): unchanged iff the state at t_i is.
  for (size_t i = 1; i < obj->keyframes.size();) {
    const Keyframe k = obj->keyframes[i];
    const Keyframe& prev = obj->keyframes[i - 1];
    bool redundant = false;
    if (k.outside) {
      redundant = prev.outside;
    } else if (!prev.outside) {
      Object without = *obj;
      without.keyframes.erase(without.keyframes.begin() + static_cast<long>(i));
      auto s = StateAt(without, k.t_us);
      redundant = s && near(s->box, k.box) && k.occluded == prev.occluded && k.attributes == prev.attributes;
    }
    if (redundant) obj->keyframes.erase(obj->keyframes.begin() + static_cast<long>(i));
    else ++i;
  }
}

std::optional<int64_t> NextKeyframe(const Object& obj, int64_t t) {
  for (const auto& k : obj.keyframes)
    if (k.t_us > t) return k.t_us;
  return std::nullopt;
}

std::optional<int64_t> PreviousKeyframe(const Object& obj, int64_t t) {
  std::optional<int64_t> r;
  for (const auto& k : obj.keyframes)
    if (k.t_us < t) r = k.t_us;
  return r;
}

namespace {

void CheckAttribute(const AttributeSpec& spec, const std::string& value, const std::string& where,
                    std::vector<std::string>* out) {
  switch (spec.type) {
    case AttrType::kSelect:
    case AttrType::kRadio:
      if (!spec.values.empty() && std::find(spec.values.begin(), spec.values.end(), value) == spec.values.end())
        out->push_back(fmt::format("{}: attribute '{}' is '{}', not one of its values", where, spec.name, value));
      break;
    case AttrType::kCheckbox:
      if (value != "true" && value != "false")
        out->push_back(fmt::format("{}: attribute '{}' is '{}', not true or false", where, spec.name, value));
      break;
    case AttrType::kNumber: {
      char* end = nullptr;
      std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0')
        out->push_back(fmt::format("{}: attribute '{}' is '{}', not a number", where, spec.name, value));
      break;
    }
    case AttrType::kText: break;
  }
}

void CheckValues(const Label& label, const AttributeValues& values, bool is_mutable, const std::string& where,
                 std::vector<std::string>* out) {
  for (const auto& [name, v] : values) {
    const AttributeSpec* spec = label.attribute(name);
    if (!spec) {
      out->push_back(fmt::format("{}: label '{}' has no attribute '{}'", where, label.name, name));
    } else if (spec->is_mutable != is_mutable) {
      out->push_back(fmt::format("{}: attribute '{}' is {}, so it belongs {}", where, name,
                                 spec->is_mutable ? "mutable" : "immutable",
                                 spec->is_mutable ? "to keyframes" : "to the object"));
    } else {
      CheckAttribute(*spec, v, where, out);
    }
  }
}

}  // namespace

bool IsValidUtf8(const std::string& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const size_t n = s.size();
  for (size_t i = 0; i < n;) {
    const unsigned c = p[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    size_t len = 0;
    unsigned cp = 0;
    if ((c & 0xE0) == 0xC0) len = 2, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0) len = 3, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0) len = 4, cp = c & 0x07;
    else return false;
    if (i + len > n) return false;
    for (size_t k = 1; k < len; ++k) {
      if ((p[i + k] & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (p[i + k] & 0x3Fu);
    }
    // Overlong forms, surrogates and code points past U+10FFFF are not UTF-8.
    if ((len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
        (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += len;
  }
  return true;
}

namespace {

// Text the files will carry must be UTF-8 (JSON and XML hold nothing else).
void CheckText(const std::string& s, const std::string& what, std::vector<std::string>* out) {
  if (!IsValidUtf8(s)) out->push_back(what + " is not valid UTF-8");
}

void CheckValuesText(const AttributeValues& v, const std::string& where, std::vector<std::string>* out) {
  for (const auto& [k, val] : v) {
    CheckText(k, where + ": an attribute name", out);
    CheckText(val, where + ": the value of an attribute", out);
  }
}

}  // namespace

std::vector<std::string> Validate(const Annotations& a) {
  std::vector<std::string> out;
  for (size_t i = 0; i < a.labels.size(); ++i) {
    const Label& l = a.labels[i];
    const std::string w = fmt::format("label {}", i);
    CheckText(l.name, w + ": the name", &out);
    CheckText(l.color, w + ": the colour", &out);
    for (const auto& spec : l.attributes) {
      CheckText(spec.name, w + ": an attribute name", &out);
      CheckText(spec.default_value, w + ": an attribute's default", &out);
      for (const auto& v : spec.values) CheckText(v, w + ": an attribute's value", &out);
    }
  }
  for (const auto& c : a.cameras) CheckText(c.name, "a camera name", &out);
  for (const auto& o : a.objects) {
    const std::string w = fmt::format("object {}", o.id);
    CheckText(o.label, w + ": the label", &out);
    CheckText(o.camera, w + ": the camera", &out);
    CheckText(o.source, w + ": the source", &out);
    CheckValuesText(o.attributes, w, &out);
    for (const auto& k : o.keyframes) CheckValuesText(k.attributes, w, &out);
  }
  if (!out.empty()) return out;  // names below are printed
  std::set<std::string> names;
  for (const auto& l : a.labels)
    if (l.name.empty() || !names.insert(l.name).second)
      out.push_back(fmt::format("label '{}' is {}", l.name, l.name.empty() ? "unnamed" : "defined twice"));
  for (const auto& c : a.cameras)
    for (size_t i = 0; i < c.frame_times_us.size(); ++i)
      if (TimeDistanceUs(c.frame_times_us[i], 0) > static_cast<uint64_t>(kMaxTimeUs)) {
        out.push_back(fmt::format("camera '{}', frame {} (t {} us): the time is beyond +-{} us", c.name, i,
                                  c.frame_times_us[i], kMaxTimeUs));
        break;
      }
  std::set<int64_t> ids;
  for (const auto& o : a.objects) {
    const std::string where = fmt::format("object {}", o.id);
    if (!ids.insert(o.id).second) out.push_back(where + ": the id is used twice");
    if (TimeDistanceUs(o.id, 0) > static_cast<uint64_t>(kMaxObjectId))
      out.push_back(fmt::format("{}: the id is beyond +-{}", where, kMaxObjectId));
    const Label* label = a.label(o.label);
    if (!label) out.push_back(fmt::format("{}: label '{}' is not in the label set", where, o.label));
    if (o.keyframes.empty()) out.push_back(where + ": no keyframe");
    if (o.kind == ObjectKind::kShape && o.keyframes.size() > 1) out.push_back(where + ": a shape has one keyframe");
    if (label) CheckValues(*label, o.attributes, false, where, &out);
    const CameraInfo* cam = a.camera(o.camera);
    for (size_t i = 0; i < o.keyframes.size(); ++i) {
      const Keyframe& k = o.keyframes[i];
      const std::string kw = fmt::format("{}, keyframe {} (t {} us)", where, i, k.t_us);
      if (i > 0 && k.t_us <= o.keyframes[i - 1].t_us) out.push_back(kw + ": keyframe times are not strictly increasing");
      if (TimeDistanceUs(k.t_us, 0) > static_cast<uint64_t>(kMaxTimeUs))
        out.push_back(fmt::format("{}: the time is beyond +-{} us", kw, kMaxTimeUs));
      if (!(std::isfinite(k.box.x) && std::isfinite(k.box.y) && std::isfinite(k.box.w) && std::isfinite(k.box.h)))
        out.push_back(kw + ": the box is not finite");
      else if (!k.outside && (k.box.w <= 0 || k.box.h <= 0))
        out.push_back(fmt::format("{}: the box is {} x {} px", kw, k.box.w, k.box.h));
      else if (!k.outside && cam && cam->width > 0 && cam->height > 0 &&
               (k.box.x < 0 || k.box.y < 0 || k.box.x + k.box.w > cam->width || k.box.y + k.box.h > cam->height))
        out.push_back(fmt::format("{}: the box ({}, {}, {} x {}) leaves the {} x {} image of camera '{}'", kw, k.box.x,
                                  k.box.y, k.box.w, k.box.h, cam->width, cam->height, cam->name));
      if (i == 0 && k.outside) out.push_back(kw + ": the first keyframe is outside");
      if (label) CheckValues(*label, k.attributes, true, kw, &out);
    }
  }
  return out;
}

Status CheckValid(const Annotations& a, const std::string& where) {
  auto problems = Validate(a);
  if (problems.empty()) return Status::Ok();
  std::string m = fmt::format("{}: {} problem{}: ", where, problems.size(), problems.size() == 1 ? "" : "s");
  for (size_t i = 0; i < problems.size() && i < 3; ++i) m += (i ? "; " : "") + problems[i];
  if (problems.size() > 3) m += "; ...";
  return Status::BadInput(m);
}

std::vector<std::pair<int64_t, int64_t>> VisibleIntervals(const Object& obj, int64_t end_us, int64_t tol) {
  std::vector<std::pair<int64_t, int64_t>> out;
  if (obj.keyframes.empty()) return out;
  if (obj.kind == ObjectKind::kShape) {
    if (!obj.keyframes.front().outside) out.emplace_back(SaturatingAdd(obj.keyframes.front().t_us, -tol),
                       SaturatingAdd(SaturatingAdd(obj.keyframes.front().t_us, tol), 1));
    return out;
  }
  bool visible = false;
  int64_t since = 0;
  for (const auto& k : obj.keyframes) {
    if (!k.outside && !visible) visible = true, since = k.t_us;
    if (k.outside && visible) {
      out.emplace_back(since, k.t_us);
      visible = false;
    }
  }
  if (visible && since < end_us) out.emplace_back(since, end_us);
  return out;
}

std::vector<std::pair<int64_t, int64_t>> CoveredIntervals(const Annotations& a, const std::string& camera,
                                                          int64_t end_us, int64_t tol) {
  std::vector<std::pair<int64_t, int64_t>> all;
  for (const auto& o : a.objects)
    if (o.camera == camera)
      for (const auto& iv : VisibleIntervals(o, end_us, tol)) all.push_back(iv);
  std::sort(all.begin(), all.end());
  std::vector<std::pair<int64_t, int64_t>> merged;
  for (const auto& iv : all) {
    if (!merged.empty() && iv.first <= merged.back().second) merged.back().second = std::max(merged.back().second, iv.second);
    else merged.push_back(iv);
  }
  return merged;
}

double AnnotatedFraction(const Annotations& a, const std::string& camera, const std::vector<int64_t>& frames) {
  if (frames.empty()) return 0.0;
  size_t n = 0;
  for (int64_t t : frames) {
    for (const auto& o : a.objects)
      if (o.camera == camera && StateAt(o, t)) {
        ++n;
        break;
      }
  }
  return static_cast<double>(n) / static_cast<double>(frames.size());
}

std::string DefaultLabelColor(size_t i) {
  static const char* palette[] = {"#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#42d4f4",
                                  "#f032e6", "#bfef45", "#fabed4", "#469990", "#dcbeff", "#9a6324"};
  return palette[i % (sizeof(palette) / sizeof(palette[0]))];
}

}  // namespace saccade::annot
