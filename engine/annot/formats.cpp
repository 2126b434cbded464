#include "engine/annot/formats.h"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <set>

#include "engine/annot/frame_sampling.h"
#include "engine/annot/saccade_json.h"
#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"

namespace saccade::annot {

namespace fs = std::filesystem;

const char* FormatName(Format f) {
  switch (f) {
    case Format::kSaccade: return "saccade";
    case Format::kCoco: return "coco";
    case Format::kCvatVideo: return "cvat-video";
    case Format::kYolo: return "yolo";
    case Format::kMot: return "mot";
    case Format::kNpy: return "npy";
    case Format::kBoxesCsv: return "csv";
  }
  return "saccade";
}

std::optional<Format> ParseFormat(const std::string& name) {
  for (Format f : {Format::kSaccade, Format::kCoco, Format::kCvatVideo, Format::kYolo, Format::kMot, Format::kNpy,
                   Format::kBoxesCsv})
    if (name == FormatName(f)) return f;
  return std::nullopt;
}

Result<Format> DetectFormat(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::exists(fs::path(path) / "obj.names")) return Format::kYolo;
    if (fs::exists(fs::path(path) / "gt" / "gt.txt")) return Format::kMot;
    return Status::BadInput(path + ": a folder, but neither YOLO (obj.names) nor MOT (gt/gt.txt)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open");
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  if (head.rfind("\x93NUMPY", 0) == 0) return Format::kNpy;
  size_t i = head.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  while (i < head.size() && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
  if (i == head.size()) return Status::BadInput(path + ": empty file");
  if (head[i] == '<') return Format::kCvatVideo;
  if (head[i] == '{' || head[i] == '[') {
    if (head.find(std::string("\"") + kSaccadeFormatTag + "\"") != std::string::npos) return Format::kSaccade;
    // Written by another program, the tag may come later: look at the whole document.
    auto j = ReadJsonFile(path);
    if (j.ok() && j->is_object() && j->value("format", std::string()) == kSaccadeFormatTag) return Format::kSaccade;
    return Format::kCoco;
  }
  const std::string first = head.substr(i, head.find('\n', i) - i);
  if (first.find("t_us") != std::string::npos || first.find("track_id") != std::string::npos) return Format::kBoxesCsv;
  if (std::isdigit(static_cast<unsigned char>(head[i])) && std::count(first.begin(), first.end(), ',') >= 5)
    return Format::kMot;
  return Status::BadInput(path + ": not an annotation format Saccade reads (Saccade JSON, COCO, CVAT XML, YOLO, "
                                 "MOT, box .npy or boxes CSV)");
}

Result<ImportResult> ImportAnnotations(const std::string& path, const ImportOptions& opt) {
  auto f = DetectFormat(path);
  if (!f.ok()) return f.status();
  return ImportAnnotations(path, *f, opt);
}

Result<ImportResult> ImportAnnotations(const std::string& path, Format f, const ImportOptions& opt) {
  Result<ImportResult> r = Status::Failure("unknown format");
  switch (f) {
    case Format::kSaccade: {
      auto a = ReadSaccadeJson(path);
      if (!a.ok()) return a.status();
      r = ImportResult{std::move(a).value(), {}};
      break;
    }
    case Format::kCoco: r = ImportCoco(path, opt); break;
    case Format::kCvatVideo: r = ImportCvatVideo(path, opt); break;
    case Format::kYolo: r = ImportYolo(path, opt); break;
    case Format::kMot: r = ImportMot(path, opt); break;
    case Format::kNpy:
    case Format::kBoxesCsv: r = ImportEventBoxes(path, opt); break;
  }
  if (!r.ok()) return r;
  std::sort(r->annotations.objects.begin(), r->annotations.objects.end(),
            [](const Object& a, const Object& b) { return a.id < b.id; });
  // What a format's file can say but the model cannot use is an error here,
  // before it can replace anyone's annotations.
  SACCADE_RETURN_IF_ERROR(CheckValid(r->annotations, path));
  return r;
}

Result<std::vector<std::string>> ExportAnnotations(const Annotations& a, const std::string& path, Format f,
                                                   const ExportOptions& opt) {
  SACCADE_RETURN_IF_ERROR(CheckValid(a, "annotations to export"));
  if ((opt.width > 0) != (opt.height > 0) || opt.width < 0 || opt.height < 0)
    return Status::InvalidArgument("an image size needs a positive width and height");
  if (opt.width > 0) {
    // The size given applies to the camera written (every camera for the formats that hold several).
    Annotations sized = a;
    auto cam = ExportCamera(a, opt.camera);
    std::vector<std::string> names;
    if (cam.ok()) names.push_back(*cam);
    for (const auto& o : a.objects)
      if (!cam.ok() && std::find(names.begin(), names.end(), o.camera) == names.end()) names.push_back(o.camera);
    for (const auto& n : names) {
      if (!sized.camera(n)) sized.cameras.push_back({n, 0, 0, FrameTimes(a, n)});
      sized.camera(n)->width = opt.width;
      sized.camera(n)->height = opt.height;
    }
    ExportOptions rest = opt;
    rest.width = rest.height = 0;
    return ExportAnnotations(sized, path, f, rest);
  }
  switch (f) {
    case Format::kSaccade: {
      SACCADE_RETURN_IF_ERROR(WriteFileAtomically(path, FormatSaccadeJson(a)));
      return std::vector<std::string>{};
    }
    case Format::kCoco: return ExportCoco(a, path, opt);
    case Format::kCvatVideo: return ExportCvatVideo(a, path, opt);
    case Format::kYolo: return ExportYolo(a, path, opt);
    case Format::kMot: return ExportMot(a, path, opt);
    case Format::kNpy: return ExportEventBoxes(a, path, true, opt);
    case Format::kBoxesCsv: return ExportEventBoxes(a, path, false, opt);
  }
  return Status::InvalidArgument("unknown format");
}

Status WriteFramesSidecar(const std::string& dir, const CameraInfo& cam) {
  // An unknown size is left out rather than written as 0.
  nlohmann::json j = {{"camera", cam.name}, {"frame_times_us", cam.frame_times_us}};
  if (cam.width > 0 && cam.height > 0) {
    j["width"] = cam.width;
    j["height"] = cam.height;
  }
  return WriteFileAtomically((fs::path(dir) / "frames.json").string(), DumpJson(j, 1) + "\n");
}

Result<CameraInfo> ReadFramesSidecar(const std::string& dir) {
  const std::string path = (fs::path(dir) / "frames.json").string();
  if (!fs::exists(path)) return Status::NotFound(path + ": no frame times");
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  nlohmann::json c = *j;
  if (c.is_object() && c.contains("camera")) {
    c["name"] = c["camera"];
    c.erase("camera");
  }
  auto cams = CamerasFromJson(nlohmann::json::array({c}), path);
  if (!cams.ok()) return cams.status();
  return cams->front();
}

std::string AnnotationStats(const Annotations& a) {
  struct Row {
    size_t objects = 0, tracks = 0, shapes = 0, keyframes = 0, boxes = 0;
  };
  std::map<std::string, Row> rows;
  std::map<std::string, std::vector<int64_t>> frames;
  for (const auto& o : a.objects)
    if (!frames.count(o.camera)) frames[o.camera] = FrameTimes(a, o.camera);
  Row total;
  for (const auto& o : a.objects) {
    Row& r = rows[o.label];
    const size_t kf = o.keyframes.size();
    size_t boxes = 0;
    for (const auto& s : SampleAtFrames(o, frames[o.camera])) boxes += s.has_value();
    for (Row* x : {&r, &total}) {
      ++x->objects;
      (o.kind == ObjectKind::kTrack ? x->tracks : x->shapes) += 1;
      x->keyframes += kf;
      x->boxes += boxes;
    }
  }
  std::string out = fmt::format("{:<20} {:>8} {:>8} {:>8} {:>10} {:>8}\n", "label", "objects", "tracks", "shapes",
                                "keyframes", "boxes");
  auto line = [&](const std::string& name, const Row& r) {
    out += fmt::format("{:<20} {:>8} {:>8} {:>8} {:>10} {:>8}\n", name, r.objects, r.tracks, r.shapes, r.keyframes,
                       r.boxes);
  };
  std::set<std::string> done;
  for (const auto& l : a.labels) {
    line(l.name, rows[l.name]);
    done.insert(l.name);
  }
  for (const auto& [name, r] : rows)
    if (!done.count(name)) line(name, r);
  line("total", total);
  for (const auto& [cam, f] : frames) out += fmt::format("camera {}: {} frames\n", cam, f.size());
  return out;
}

}  // namespace saccade::annot
