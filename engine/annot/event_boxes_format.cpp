// Timestamp-keyed boxes: the event datasets' *_bbox.npy (t, x, y, w, h,
// class_id, track_id, class_confidence; formats notes section 8) and the boxes
// CSV of the detectors and the simulator (t_us, track_id, class, x, y, w, h,
// score, camera). Every distinct time is a frame; a track missing from a frame
// between two it is on is outside there. Class names of the .npy live in a
// label map beside it (<stem>_label_map.json, or Prophesee's
// label_map_dictionary.json), {"0": "car", ...}.
#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <set>

#include "engine/annot/formats.h"
#include "engine/annot/frame_sampling.h"
#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"
#include "engine/core/time_range.h"
#include "engine/io/boxes.h"

namespace saccade::annot {

namespace fs = std::filesystem;

namespace {

fs::path LabelMapPath(const std::string& npy) {
  fs::path p(npy);
  return p.parent_path() / (p.stem().string() + "_label_map.json");
}

Result<std::map<std::string, std::string>> ReadLabelMap(const std::string& npy) {
  std::map<std::string, std::string> out;
  fs::path p = LabelMapPath(npy);
  if (!fs::exists(p)) p = fs::path(npy).parent_path() / "label_map_dictionary.json";
  if (!fs::exists(p)) return out;
  auto j = ReadJsonFile(p.string());
  if (!j.ok()) return j.status();
  if (!j->is_object()) return Status::BadInput(p.string() + ": expected an object {\"class id\": \"name\"}");
  for (auto it = j->begin(); it != j->end(); ++it) {
    if (!it->is_string()) return Status::BadInput(fmt::format("{}: \"{}\": expected a name", p.string(), it.key()));
    out[it.key()] = it->get<std::string>();
  }
  return out;
}

double ScoreOf(const BoxState& s) {
  auto it = s.attributes.find("score");
  if (it == s.attributes.end()) return 1.0;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  return *end == '\0' ? v : 1.0;
}

}  // namespace

Result<std::vector<std::string>> ExportEventBoxes(const Annotations& a, const std::string& path, bool npy,
                                                  const ExportOptions& opt) {
  std::string only;
  if (npy) {
    auto cam = ExportCamera(a, opt.camera);
    if (!cam.ok()) return cam.status();
    only = *cam;
  } else {
    only = opt.camera;
  }
  std::map<std::string, std::vector<int64_t>> frames;
  std::vector<io::Box> boxes;
  size_t attributes = 0;
  for (const auto& o : a.objects) {
    if (!only.empty() && o.camera != only) continue;
    if (!frames.count(o.camera)) frames[o.camera] = FrameTimes(a, o.camera);
    const auto& f = frames[o.camera];
    const auto samples = SampleAtFrames(o, f);
    for (size_t i = 0; i < samples.size(); ++i) {
      if (!samples[i]) continue;
      const Rect& b = samples[i]->box;
      io::Box x;
      x.t_us = f[i];
      x.track_id = o.id;  // shapes too: a track seen once comes back as a shape, with its id
      x.label = npy ? std::to_string(a.label_index(o.label)) : o.label;
      x.x = b.x;
      x.y = b.y;
      x.w = b.w;
      x.h = b.h;
      x.score = ScoreOf(*samples[i]);
      x.camera = o.camera;
      attributes += samples[i]->attributes.size() > samples[i]->attributes.count("score");
      boxes.push_back(x);
    }
  }
  std::stable_sort(boxes.begin(), boxes.end(), [](const io::Box& x, const io::Box& y) {
    return std::tie(x.t_us, x.camera, x.track_id) < std::tie(y.t_us, y.camera, y.track_id);
  });
  std::vector<std::string> notes;
  if (npy) {
    SACCADE_RETURN_IF_ERROR(io::WriteBoxesNpy(path, boxes));
    nlohmann::json map = nlohmann::json::object();
    for (size_t i = 0; i < a.labels.size(); ++i) map[std::to_string(i)] = a.labels[i].name;
    SACCADE_RETURN_IF_ERROR(WriteFileAtomically(LabelMapPath(path).string(), DumpJson(map, 1) + "\n"));
    notes.push_back("the .npy holds coordinates as 32-bit floats and no occlusion; shapes come back as tracks seen "
                    "once (shapes again)");
  } else {
    SACCADE_RETURN_IF_ERROR(io::WriteBoxesCsv(path, boxes));
    notes.push_back("the boxes CSV holds no occlusion");
  }
  if (attributes) notes.push_back("attributes other than score are not written");
  return notes;
}

Result<ImportResult> ImportEventBoxes(const std::string& path, const ImportOptions& opt) {
  auto f = DetectFormat(path);
  if (!f.ok()) return f.status();
  const bool npy = *f == Format::kNpy;
  auto boxes = npy ? io::ReadBoxesNpy(path) : io::ReadBoxesCsv(path);
  if (!boxes.ok()) return boxes.status();
  ImportResult r;
  std::map<std::string, std::string> names;
  if (npy) {
    auto m = ReadLabelMap(path);
    if (!m.ok()) return m.status();
    names = std::move(m).value();
    // The map's order is the class order, so exports number classes the same way.
    std::vector<std::pair<long, std::string>> ordered;
    for (const auto& [id, name] : names) ordered.emplace_back(std::strtol(id.c_str(), nullptr, 10), name);
    std::sort(ordered.begin(), ordered.end());
    for (const auto& [id, name] : ordered)
      if (!r.annotations.label(name)) r.annotations.labels.push_back({name, DefaultLabelColor(r.annotations.labels.size()), {}});
    if (names.empty()) r.notes.push_back("no label map beside the .npy: labels are the class ids");
  }
  // One timeline per camera: its distinct box times are its frames. A file that
  // names its cameras keeps them: --camera then selects that camera's rows, and
  // never relabels one camera's boxes as another's. Rows without a camera take
  // --camera (else "event").
  std::map<std::string, std::vector<const io::Box*>> per_camera;
  std::set<std::string> named;
  for (const auto& b : *boxes) {
    if (!b.camera.empty()) named.insert(b.camera);
    if (!opt.camera.empty() && !b.camera.empty() && b.camera != opt.camera) continue;
    std::string cam = b.camera.empty() ? (opt.camera.empty() ? "event" : opt.camera) : b.camera;
    per_camera[cam].push_back(&b);
  }
  if (!opt.camera.empty() && !named.empty() && per_camera.empty()) {
    std::string list;
    for (const auto& n : named) list += (list.empty() ? "" : ", ") + n;
    return Status::BadInput(fmt::format("{}: no boxes on camera '{}': the file's rows are on {} (its camera column "
                                        "names them; boxes are not moved to another camera)",
                                        path, opt.camera, list));
  }
  if (!opt.camera.empty() && named.size() > 1)
    r.notes.push_back(fmt::format("kept the rows of camera '{}' only; the file also has boxes on other cameras",
                                  opt.camera));
  for (const auto& [cam, list] : per_camera) {
    std::set<int64_t> times;
    for (const io::Box* b : list) times.insert(b->t_us);
    std::vector<int64_t> frames(times.begin(), times.end());
    std::vector<FrameBox> fb;
    for (const io::Box* b : list) {
      FrameBox x;
      x.track_id = b->track_id;
      auto n = names.find(b->label);
      x.label = n != names.end() ? n->second : b->label;
      x.frame = static_cast<size_t>(std::lower_bound(frames.begin(), frames.end(), b->t_us) - frames.begin());
      x.box = {b->x, b->y, b->w, b->h};
      if (b->score != 1.0) x.attributes["score"] = fmt::format("{}", b->score);
      fb.push_back(std::move(x));
    }
    auto objects = BuildObjects(fb, frames, cam, &r.annotations.labels, &r.notes);
    // Ids are unique over all cameras.
    const int64_t base = r.annotations.next_id() - 1;
    for (auto& o : objects) {
      if (!r.annotations.objects.empty()) o.id = SaturatingAdd(o.id, base);
      r.annotations.objects.push_back(std::move(o));
    }
    r.annotations.cameras.push_back({cam, 0, 0, frames});
  }
  return r;
}

}  // namespace saccade::annot
