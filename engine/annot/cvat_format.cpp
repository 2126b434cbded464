// CVAT for video 1.1 XML: the task's labels with their attributes, then one
// <track> per object with a <box> on every frame from its first one, keyframe
// flags, and an outside="1" keyframe on the frame after each visible run.
// Shapes become single-frame tracks, as CVAT exports them. Saccade adds a
// <saccade> element to <meta> with the camera and its frame times.
#include <algorithm>
#include <fmt/format.h>
#include <map>
#include <sstream>
#include <tinyxml2.h>

#include "engine/annot/formats.h"
#include "engine/annot/frame_sampling.h"
#include "engine/core/atomic_file.h"
#include "engine/core/time_range.h"

namespace saccade::annot {

using tinyxml2::XMLElement;
using tinyxml2::XMLPrinter;

namespace {

void Leaf(XMLPrinter& p, const char* name, const std::string& text) {
  p.OpenElement(name);
  p.PushText(text.c_str());
  p.CloseElement();
}

std::string Num(double v) { return fmt::format("{}", v); }

const char* CvatSource(const std::string& s) {
  if (s == "imported") return "file";
  return s.c_str();
}

std::string SaccadeSource(const std::string& s) { return s == "file" ? "imported" : s; }

}  // namespace

Result<std::vector<std::string>> ExportCvatVideo(const Annotations& a, const std::string& path,
                                                 const ExportOptions& opt) {
  auto cam = ExportCamera(a, opt.camera);
  if (!cam.ok()) return cam.status();
  SACCADE_RETURN_IF_ERROR(CheckImageSize(a, *cam, "CVAT's XML"));
  const std::vector<int64_t> frames = FrameTimes(a, *cam);
  const CameraInfo* info = a.camera(*cam);
  const size_t n = frames.size();
  XMLPrinter p;
  p.PushHeader(false, true);
  p.OpenElement("annotations");
  Leaf(p, "version", "1.1");
  p.OpenElement("meta");
  p.OpenElement("task");
  Leaf(p, "id", "0");
  Leaf(p, "name", "saccade");
  Leaf(p, "size", std::to_string(n));
  Leaf(p, "mode", "interpolation");
  Leaf(p, "overlap", "0");
  Leaf(p, "flipped", "False");
  Leaf(p, "start_frame", "0");
  Leaf(p, "stop_frame", std::to_string(n ? n - 1 : 0));
  p.OpenElement("labels");
  for (const auto& l : a.labels) {
    p.OpenElement("label");
    Leaf(p, "name", l.name);
    Leaf(p, "color", l.color);
    Leaf(p, "type", "bbox");
    p.OpenElement("attributes");
    for (const auto& at : l.attributes) {
      p.OpenElement("attribute");
      Leaf(p, "name", at.name);
      Leaf(p, "mutable", at.is_mutable ? "True" : "False");
      Leaf(p, "input_type", AttrTypeName(at.type));
      Leaf(p, "default_value", at.default_value);
      std::string values;
      for (size_t i = 0; i < at.values.size(); ++i) values += (i ? "\n" : "") + at.values[i];
      Leaf(p, "values", values);
      p.CloseElement();
    }
    p.CloseElement();
    p.CloseElement();
  }
  p.CloseElement();  // labels
  p.OpenElement("segments");
  p.OpenElement("segment");
  Leaf(p, "id", "0");
  Leaf(p, "start", "0");
  Leaf(p, "stop", std::to_string(n ? n - 1 : 0));
  p.CloseElement();
  p.CloseElement();
  p.OpenElement("original_size");
  Leaf(p, "width", std::to_string(info->width));
  Leaf(p, "height", std::to_string(info->height));
  p.CloseElement();
  p.CloseElement();  // task
  p.OpenElement("saccade");
  p.PushAttribute("camera", cam->c_str());
  std::string times;
  for (size_t i = 0; i < n; ++i) times += (i ? " " : "") + std::to_string(frames[i]);
  Leaf(p, "frame_times_us", times);
  p.CloseElement();
  p.CloseElement();  // meta

  size_t flags = 0, other = 0;
  for (const auto& o : a.objects) {
    if (o.camera != *cam) {
      ++other;
      continue;
    }
    flags += o.locked || o.hidden;
    const auto samples = SampleAtFrames(o, frames);
    p.OpenElement("track");
    p.PushAttribute("id", std::to_string(o.id).c_str());
    p.PushAttribute("label", o.label.c_str());
    p.PushAttribute("source", CvatSource(o.source));
    const BoxState* last = nullptr;
    auto box = [&](size_t f, const BoxState& s, bool outside, bool keyframe) {
      p.OpenElement("box");
      p.PushAttribute("frame", std::to_string(f).c_str());
      p.PushAttribute("xtl", Num(s.box.x).c_str());
      p.PushAttribute("ytl", Num(s.box.y).c_str());
      p.PushAttribute("xbr", Num(s.box.x + s.box.w).c_str());
      p.PushAttribute("ybr", Num(s.box.y + s.box.h).c_str());
      p.PushAttribute("outside", outside ? "1" : "0");
      p.PushAttribute("occluded", s.occluded ? "1" : "0");
      p.PushAttribute("keyframe", keyframe ? "1" : "0");
      p.PushAttribute("z_order", std::to_string(o.z_order).c_str());
      for (const auto& [k, v] : s.attributes) {
        p.OpenElement("attribute");
        p.PushAttribute("name", k.c_str());
        p.PushText(v.c_str());
        p.CloseElement();
      }
      p.CloseElement();
    };
    for (size_t f = 0; f < n; ++f) {
      if (samples[f]) {
        const bool key = o.kind == ObjectKind::kShape || samples[f]->keyframe || !last;
        box(f, *samples[f], false, key);
        last = &*samples[f];
      } else if (last) {
        // The outside keyframe's own box when it is on this frame, else the last one seen.
        BoxState hidden = *last;
        for (const auto& k : o.keyframes)
          if (k.outside && k.t_us == frames[f]) {
            hidden.box = k.box;
            hidden.occluded = k.occluded;
            hidden.attributes = o.attributes;
            for (const auto& [name, v] : k.attributes) hidden.attributes[name] = v;
          }
        box(f, hidden, true, true);
        last = nullptr;
      }
    }
    p.CloseElement();
  }
  p.CloseElement();  // annotations
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically(path, p.CStr()));
  std::vector<std::string> notes;
  if (other) notes.push_back(fmt::format("{} object(s) on other cameras not written", other));
  if (flags) notes.push_back("lock and hide are not part of CVAT's XML and were not written");
  return notes;
}

namespace {

std::string Text(const XMLElement* parent, const char* name) {
  const XMLElement* e = parent ? parent->FirstChildElement(name) : nullptr;
  return e && e->GetText() ? e->GetText() : "";
}

Status AttrError(const std::string& path, const XMLElement* e, const std::string& what) {
  return Status::BadInput(fmt::format("{}:{}: <{}>: {}", path, e->GetLineNum(), e->Name(), what));
}

Status ReadLabels(const std::string& path, const XMLElement* labels, std::vector<Label>* out) {
  for (const XMLElement* l = labels ? labels->FirstChildElement("label") : nullptr; l;
       l = l->NextSiblingElement("label")) {
    Label label;
    label.name = Text(l, "name");
    if (label.name.empty()) return AttrError(path, l, "a label without a name");
    label.color = Text(l, "color");
    if (label.color.empty()) label.color = DefaultLabelColor(out->size());
    const XMLElement* attrs = l->FirstChildElement("attributes");
    for (const XMLElement* a = attrs ? attrs->FirstChildElement("attribute") : nullptr; a;
         a = a->NextSiblingElement("attribute")) {
      AttributeSpec s;
      s.name = Text(a, "name");
      s.is_mutable = Text(a, "mutable") == "True" || Text(a, "mutable") == "true";
      auto type = ParseAttrType(Text(a, "input_type"));
      if (!type) return AttrError(path, a, fmt::format("unknown input_type '{}'", Text(a, "input_type")));
      s.type = *type;
      s.default_value = Text(a, "default_value");
      std::istringstream values(Text(a, "values"));
      for (std::string v; std::getline(values, v);)
        if (!v.empty()) s.values.push_back(v);
      label.attributes.push_back(std::move(s));
    }
    out->push_back(std::move(label));
  }
  return Status::Ok();
}

}  // namespace

Result<ImportResult> ImportCvatVideo(const std::string& path, const ImportOptions& opt) {
  tinyxml2::XMLDocument doc;
  const auto err = doc.LoadFile(path.c_str());
  if (err == tinyxml2::XML_ERROR_FILE_NOT_FOUND || err == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED)
    return Status::NotFound(path + ": cannot open");
  if (err != tinyxml2::XML_SUCCESS)
    return Status::BadInput(fmt::format("{}:{}: not valid XML ({})", path, doc.ErrorLineNum(), doc.ErrorStr()));
  const XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "annotations")
    return Status::BadInput(path + ": the root element is not <annotations>");
  if (root->FirstChildElement("image"))
    return Status::Unsupported(fmt::format("{}:{}: this is CVAT for images (<image> elements); export the task as "
                                           "CVAT for video 1.1",
                                           path, root->FirstChildElement("image")->GetLineNum()));
  ImportResult r;
  const XMLElement* meta = root->FirstChildElement("meta");
  const XMLElement* task = meta ? meta->FirstChildElement("task") : nullptr;
  if (!task && meta) task = meta->FirstChildElement("job");
  SACCADE_RETURN_IF_ERROR(ReadLabels(path, task ? task->FirstChildElement("labels") : nullptr, &r.annotations.labels));
  const XMLElement* size = task ? task->FirstChildElement("original_size") : nullptr;
  const int width = std::atoi(Text(size, "width").c_str()), height = std::atoi(Text(size, "height").c_str());

  // Frame times: Saccade's element, else the task's frame count at the given period.
  std::vector<int64_t> frames;
  std::string camera = opt.camera;
  if (const XMLElement* s = meta ? meta->FirstChildElement("saccade") : nullptr) {
    if (camera.empty() && s->Attribute("camera")) camera = s->Attribute("camera");
    std::istringstream in(Text(s, "frame_times_us"));
    for (int64_t t; in >> t;) {
      if (!frames.empty() && t <= frames.back()) return AttrError(path, s, "frame times must increase");
      frames.push_back(t);
    }
  }
  if (camera.empty()) camera = "event";

  // CVAT numbers a task's frames 0..size-1; its source frames are start_frame +
  // k * step (frame_filter "step=N"). Without Saccade's times, frame k goes at its
  // source frame's time.
  int64_t start_frame = 0, step = 1;
  if (task) {
    const std::string sf = Text(task, "start_frame"), ff = Text(task, "frame_filter");
    if (!sf.empty()) start_frame = std::max<int64_t>(0, std::atoll(sf.c_str()));
    const size_t at = ff.find("step=");
    if (at != std::string::npos) step = std::max<int64_t>(1, std::atoll(ff.c_str() + at + 5));
  }

  // Saccade annotates boxes: tracks of other shapes (points, polylines, polygons,
  // skeletons, ellipses, cuboids, masks) and tags are skipped and counted.
  std::map<std::string, size_t> skipped;
  for (const XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string n = e->Name();
    if (n != "track" && n != "version" && n != "meta") ++skipped["<" + n + ">"];
  }
  std::vector<FrameBox> boxes;
  size_t max_frame = 0;
  for (const XMLElement* t = root->FirstChildElement("track"); t; t = t->NextSiblingElement("track")) {
    int64_t id = 0;
    if (t->QueryInt64Attribute("id", &id) != tinyxml2::XML_SUCCESS || id < 0)
      return AttrError(path, t, "'id' is missing or not a non-negative integer");
    const char* label = t->Attribute("label");
    if (!label) return AttrError(path, t, fmt::format("track {} has no label", id));
    const std::string source = SaccadeSource(t->Attribute("source") ? t->Attribute("source") : "manual");
    const XMLElement* first = t->FirstChildElement();
    if (first && std::string(first->Name()) != "box") {
      ++skipped[std::string(first->Name()) + " track"];
      continue;
    }
    for (const XMLElement* b = t->FirstChildElement(); b; b = b->NextSiblingElement()) {
      if (std::string(b->Name()) != "box")
        return AttrError(path, b, fmt::format("track {}: a box track with a <{}> in it", id, b->Name()));
      FrameBox fb;
      fb.track_id = id;
      fb.label = label;
      fb.source = source;
      int64_t frame = 0;
      if (b->QueryInt64Attribute("frame", &frame) != tinyxml2::XML_SUCCESS || frame < 0)
        return AttrError(path, b, fmt::format("track {}: 'frame' is missing or not a non-negative integer", id));
      fb.frame = static_cast<size_t>(frame);
      max_frame = std::max(max_frame, fb.frame);
      double c[4];
      const char* names[4] = {"xtl", "ytl", "xbr", "ybr"};
      for (int k = 0; k < 4; ++k)
        if (b->QueryDoubleAttribute(names[k], &c[k]) != tinyxml2::XML_SUCCESS)
          return AttrError(path, b, fmt::format("track {}, frame {}: '{}' is missing or not a number", id, frame, names[k]));
      fb.box = {c[0], c[1], c[2] - c[0], c[3] - c[1]};
      fb.outside = b->IntAttribute("outside", 0) != 0;
      fb.occluded = b->IntAttribute("occluded", 0) != 0;
      fb.keyframe = b->IntAttribute("keyframe", 1) != 0;
      fb.z_order = b->IntAttribute("z_order", 0);
      for (const XMLElement* at = b->FirstChildElement("attribute"); at; at = at->NextSiblingElement("attribute")) {
        if (!at->Attribute("name")) return AttrError(path, at, "an attribute without a name");
        fb.attributes[at->Attribute("name")] = at->GetText() ? at->GetText() : "";
      }
      boxes.push_back(std::move(fb));
    }
  }
  if (frames.empty()) {
    size_t n = static_cast<size_t>(std::atoll(Text(task, "size").c_str()));
    n = std::max(n, boxes.empty() ? 0 : max_frame + 1);
    for (size_t i = 0; i < n; ++i)
      frames.push_back(SaturatingMul(SaturatingAdd(start_frame, SaturatingMul(static_cast<int64_t>(i), step)),
                                     opt.frame_period_us));
    if (start_frame == 0 && step == 1)
      r.notes.push_back(fmt::format("the file carries no frame times: frame k placed at k x {} us", opt.frame_period_us));
    else
      r.notes.push_back(fmt::format("the file carries no frame times: task frame k is source frame {} + {} k, placed "
                                    "at {} us per source frame",
                                    start_frame, step, opt.frame_period_us));
  } else if (!boxes.empty() && max_frame >= frames.size()) {
    return Status::BadInput(fmt::format("{}: a box is on frame {}, but the file lists {} frame times", path, max_frame,
                                        frames.size()));
  }
  // Immutable attributes are repeated on every box; split them off by the specs.
  r.annotations.objects = BuildObjects(boxes, frames, camera, &r.annotations.labels, &r.notes);
  if (!skipped.empty()) {
    std::string list;
    for (const auto& [kind, n] : skipped) list += fmt::format("{}{} {}", list.empty() ? "" : ", ", n, kind);
    r.notes.push_back("skipped what is not a box (" + list + "): Saccade annotates bounding boxes");
  }
  r.annotations.cameras.push_back({camera, width, height, frames});
  return r;
}

}  // namespace saccade::annot
