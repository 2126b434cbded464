#include "engine/annot/frame_sampling.h"

#include "engine/core/time_range.h"

#include <algorithm>
#include <fmt/format.h>
#include <set>

namespace saccade::annot {

std::vector<int64_t> FrameTimes(const Annotations& a, const std::string& camera) {
  if (const CameraInfo* c = a.camera(camera); c && !c->frame_times_us.empty()) return c->frame_times_us;
  std::set<int64_t> t;
  for (const auto& o : a.objects)
    if (o.camera == camera)
      for (const auto& k : o.keyframes) t.insert(k.t_us);
  return {t.begin(), t.end()};
}

int NearestFrame(const std::vector<int64_t>& frames, int64_t t) {
  if (frames.empty()) return -1;
  auto it = std::lower_bound(frames.begin(), frames.end(), t);
  if (it == frames.end()) return static_cast<int>(frames.size()) - 1;
  if (it == frames.begin()) return 0;
  auto prev = it - 1;
  return static_cast<int>((TimeDistanceUs(t, *prev) <= TimeDistanceUs(*it, t) ? prev : it) - frames.begin());
}

std::vector<std::optional<BoxState>> SampleAtFrames(const Object& obj, const std::vector<int64_t>& frames) {
  std::vector<std::optional<BoxState>> out(frames.size());
  if (obj.kind == ObjectKind::kShape) {
    if (obj.keyframes.empty() || obj.keyframes.front().outside) return out;
    const int f = NearestFrame(frames, obj.keyframes.front().t_us);
    if (f >= 0) out[static_cast<size_t>(f)] = StateAt(obj, obj.keyframes.front().t_us);
    return out;
  }
  for (size_t i = 0; i < frames.size(); ++i) out[i] = StateAt(obj, frames[i]);
  return out;
}

Result<std::string> ExportCamera(const Annotations& a, const std::string& wanted) {
  if (!wanted.empty()) return wanted;
  std::set<std::string> cams;
  for (const auto& o : a.objects) cams.insert(o.camera);
  if (cams.size() > 1)
    return Status::InvalidArgument(fmt::format(
        "the annotations have objects on {} cameras ({}); this format holds one: choose it with --camera",
        cams.size(), fmt::join(cams, ", ")));
  if (cams.empty()) return a.cameras.empty() ? std::string("event") : a.cameras.front().name;
  return *cams.begin();
}

Status CheckImageSize(const Annotations& a, const std::string& camera, const char* format) {
  const CameraInfo* c = a.camera(camera);
  if (c && c->width > 0 && c->height > 0) return Status::Ok();
  return Status::InvalidArgument(fmt::format(
      "{} stores each image's size, and camera '{}' has none in the annotations: give --width and --height, or "
      "--session SESSION to take it from the session's rig or recording",
      format, camera));
}

std::vector<Object> BuildObjects(const std::vector<FrameBox>& boxes, const std::vector<int64_t>& frames,
                                 const std::string& camera, std::vector<Label>* labels,
                                 std::vector<std::string>* notes) {
  // Group by key (boxes without a key are shapes, each on its own).
  std::map<int64_t, std::vector<const FrameBox*>> tracks;
  std::vector<const FrameBox*> shapes;
  for (const auto& b : boxes) (b.track_id < 0 ? shapes.push_back(&b) : tracks[b.track_id].push_back(&b));
  for (auto& [key, v] : tracks)
    std::stable_sort(v.begin(), v.end(), [](const FrameBox* x, const FrameBox* y) { return x->frame < y->frame; });

  // Labels and attribute specifications the file did not define.
  std::map<std::string, std::set<std::string>> varying;  // label -> attributes that change within a track
  for (const auto& [key, v] : tracks)
    for (const FrameBox* b : v)
      for (const auto& [name, value] : b->attributes) {
        auto it = v.front()->attributes.find(name);
        if (it == v.front()->attributes.end() || it->second != value) varying[b->label].insert(name);
      }
  std::set<std::string> added_labels, added_attrs;
  auto label_of = [&](const FrameBox& b) -> Label& {
    auto it = std::find_if(labels->begin(), labels->end(), [&](const Label& l) { return l.name == b.label; });
    if (it == labels->end()) {
      labels->push_back({b.label, DefaultLabelColor(labels->size()), {}});
      added_labels.insert(b.label);
      return labels->back();
    }
    return *it;
  };
  auto spec_of = [&](Label& l, const std::string& name) -> const AttributeSpec& {
    if (const AttributeSpec* s = l.attribute(name)) return *s;
    AttributeSpec s;
    s.name = name;
    s.type = AttrType::kText;
    s.is_mutable = varying[l.name].count(name) > 0;
    l.attributes.push_back(s);
    added_attrs.insert(l.name + "." + name);
    return l.attributes.back();
  };
  auto split = [&](const FrameBox& b, AttributeValues* immut, AttributeValues* mut) {
    Label& l = label_of(b);
    for (const auto& [name, value] : b.attributes) (spec_of(l, name).is_mutable ? *mut : *immut)[name] = value;
  };

  std::vector<Object> out;
  std::vector<FrameBox> single;
  single.reserve(tracks.size());
  // New ids follow the largest track id; after an absurd one (Validate refuses
  // it later) they fill gaps from 1, so counting up cannot overflow.
  int64_t id = tracks.empty() || tracks.rbegin()->first >= kMaxObjectId ? 1 : tracks.rbegin()->first + 1;
  for (const auto& [track_id, v] : tracks) {
    Object o;
    o.id = track_id;
    o.label = v.front()->label;
    o.camera = camera;
    o.kind = ObjectKind::kTrack;
    o.source = v.front()->source.empty() ? "imported" : v.front()->source;
    o.z_order = v.front()->z_order;
    const bool flags = std::any_of(v.begin(), v.end(), [](const FrameBox* b) { return b->keyframe.has_value(); });
    const bool explicit_outside = std::any_of(v.begin(), v.end(), [](const FrameBox* b) { return b->outside; });
    for (size_t i = 0; i < v.size(); ++i) {
      const FrameBox& b = *v[i];
      if (b.frame >= frames.size()) continue;
      Keyframe k;
      k.t_us = frames[b.frame];
      k.box = b.box;
      k.outside = b.outside;
      k.occluded = b.occluded;
      split(b, &o.attributes, &k.attributes);
      const bool run_starts = i == 0 || v[i - 1]->frame + 1 < b.frame;
      const bool keep = !flags || b.keyframe.value_or(false) || run_starts;
      if (keep && (o.keyframes.empty() || o.keyframes.back().t_us < k.t_us)) o.keyframes.push_back(k);
      const bool run_ends = i + 1 == v.size() || v[i + 1]->frame > b.frame + 1;
      if (!explicit_outside && !b.outside && run_ends && b.frame + 1 < frames.size()) {
        Keyframe out_k = k;
        out_k.t_us = frames[b.frame + 1];
        out_k.outside = true;
        o.keyframes.push_back(out_k);
      }
    }
    if (!flags) RemoveRedundantKeyframes(&o);
    if (!o.keyframes.empty()) out.push_back(std::move(o));
  }
  // A track seen on a single frame is what the frame formats make of a shape.
  for (auto it = out.begin(); it != out.end();) {
    const size_t visible = std::count_if(it->keyframes.begin(), it->keyframes.end(), [](const Keyframe& k) { return !k.outside; });
    const auto& v = tracks[it->id];
    const size_t frames_seen = std::count_if(v.begin(), v.end(), [](const FrameBox* b) { return !b->outside; });
    if (visible == 1 && frames_seen == 1) {
      FrameBox b = **std::find_if(v.begin(), v.end(), [](const FrameBox* x) { return !x->outside; });
      b.track_id = -1;
      b.id_hint = it->id;
      single.push_back(b);
      it = out.erase(it);
    } else {
      ++it;
    }
  }
  for (const FrameBox& b : single) shapes.push_back(&b);
  std::set<int64_t> used;
  for (const auto& o : out) used.insert(o.id);
  for (const FrameBox* b : shapes)
    if (b->id_hint >= 0) used.insert(b->id_hint);
  for (const FrameBox* b : shapes) {
    if (b->frame >= frames.size() || b->outside) continue;
    Object o;
    if (b->id_hint >= 0) {
      o.id = b->id_hint;
    } else {
      while (used.count(id)) ++id;
      o.id = id++;
    }
    o.label = b->label;
    o.camera = camera;
    o.kind = ObjectKind::kShape;
    o.source = b->source.empty() ? "imported" : b->source;
    o.z_order = b->z_order;
    Keyframe k;
    k.t_us = frames[b->frame];
    k.box = b->box;
    k.occluded = b->occluded;
    split(*b, &o.attributes, &k.attributes);
    o.keyframes.push_back(k);
    out.push_back(std::move(o));
  }
  if (!added_labels.empty())
    notes->push_back(fmt::format("labels not defined by the file, added: {}", fmt::join(added_labels, ", ")));
  if (!added_attrs.empty())
    notes->push_back(fmt::format("attributes without a specification, added as text: {}", fmt::join(added_attrs, ", ")));
  return out;
}

}  // namespace saccade::annot
