// The folder formats. YOLO 1.1 as CVAT writes it: obj.names, obj.data,
// train.txt and obj_train_data/frame_NNNNNN.txt with "class cx cy w h"
// normalised to the image. MOTChallenge as CVAT's MOT 1.1: gt/gt.txt with
// "frame, id, left, top, width, height, consider, class, visibility" (frames
// and classes 1-based) and gt/labels.txt. Both get Saccade's frames.json, so
// they re-import onto the same times.
#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "engine/annot/formats.h"
#include "engine/core/media.h"
#include "engine/annot/frame_sampling.h"
#include "engine/core/atomic_file.h"

namespace saccade::annot {

namespace fs = std::filesystem;

namespace {

Status MakeDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError(fmt::format("{}: cannot create the folder ({})", dir.string(), ec.message()));
  return Status::Ok();
}

Result<std::vector<std::string>> ReadLines(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return Status::NotFound(path.string() + ": cannot open");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(l);
  }
  return lines;
}

// Splits on commas or blanks and parses every field as a number.
bool ParseNumbers(const std::string& line, std::vector<double>* out) {
  out->clear();
  std::string s = line;
  std::replace(s.begin(), s.end(), ',', ' ');
  std::istringstream in(s);
  std::string field;
  while (in >> field) {
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (*end != '\0') return false;
    out->push_back(v);
  }
  return true;
}

// Whether v is a whole number in [lo, hi] (checked before any cast: casting a
// float beyond the integer's range is undefined).
bool WholeIn(double v, double lo, double hi) { return v >= lo && v <= hi && v == std::floor(v); }

// Frame times and image size of a folder: its frames.json, else `n` frames at the period.
CameraInfo FolderCamera(const std::string& dir, size_t n, const ImportOptions& opt, std::vector<std::string>* notes,
                        Status* error) {
  auto side = ReadFramesSidecar(dir);
  if (side.ok()) {
    CameraInfo c = std::move(side).value();
    if (!opt.camera.empty()) c.name = opt.camera;
    return c;
  }
  if (side.status().code() != StatusCode::kNotFound) *error = side.status();
  CameraInfo c{opt.camera.empty() ? "event" : opt.camera, opt.width, opt.height, {}};
  // Frame numbers come from the files: a damaged one must not size the list.
  constexpr size_t kMaxFrames = 10'000'000;  // 3.9 days at 30 fps
  if (n > kMaxFrames) {
    *error = Status::BadInput(fmt::format("{}: a frame number of {} is beyond {} frames", dir, n, kMaxFrames));
    return c;
  }
  for (size_t i = 0; i < n; ++i) c.frame_times_us.push_back(static_cast<int64_t>(i) * opt.frame_period_us);
  notes->push_back(fmt::format("no frames.json: frame k placed at k x {} us", opt.frame_period_us));
  return c;
}

struct ExportSetup {
  std::string camera;
  std::vector<int64_t> frames;
  CameraInfo info;
};

Result<ExportSetup> Setup(const Annotations& a, const ExportOptions& opt) {
  auto cam = ExportCamera(a, opt.camera);
  if (!cam.ok()) return cam.status();
  ExportSetup s{*cam, FrameTimes(a, *cam), {}};
  if (const CameraInfo* c = a.camera(*cam)) s.info = *c;
  s.info.name = *cam;
  s.info.frame_times_us = s.frames;
  return s;
}

}  // namespace

Result<std::vector<std::string>> ExportYolo(const Annotations& a, const std::string& dir, const ExportOptions& opt) {
  auto s = Setup(a, opt);
  if (!s.ok()) return s.status();
  SACCADE_RETURN_IF_ERROR(CheckImageSize(a, s->camera, "YOLO (boxes normalised to the image)"));
  const fs::path root(dir);
  SACCADE_RETURN_IF_ERROR(MakeDir(root / "obj_train_data"));
  std::string names, train;
  for (const auto& l : a.labels) names += l.name + "\n";
  std::vector<std::string> per_frame(s->frames.size());
  size_t tracks = 0, attributes = 0;
  for (const auto& o : a.objects) {
    if (o.camera != s->camera) continue;
    tracks += o.kind == ObjectKind::kTrack;
    attributes += !o.attributes.empty();
    const auto samples = SampleAtFrames(o, s->frames);
    const double W = s->info.width, H = s->info.height;
    for (size_t f = 0; f < samples.size(); ++f) {
      if (!samples[f]) continue;
      const Rect& b = samples[f]->box;
      per_frame[f] += fmt::format("{} {} {} {} {}\n", a.label_index(o.label), (b.x + b.w / 2) / W,
                                  (b.y + b.h / 2) / H, b.w / W, b.h / H);
    }
  }
  for (size_t f = 0; f < s->frames.size(); ++f) {
    SACCADE_RETURN_IF_ERROR(
        WriteFileAtomically((root / "obj_train_data" / fmt::format("frame_{:06d}.txt", f)).string(), per_frame[f]));
    train += fmt::format("data/obj_train_data/frame_{:06d}.png\n", f);
  }
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically((root / "obj.names").string(), names));
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically(
      (root / "obj.data").string(),
      fmt::format("classes = {}\ntrain = data/train.txt\nnames = data/obj.names\nbackup = backup/\n", a.labels.size())));
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically((root / "train.txt").string(), train));
  SACCADE_RETURN_IF_ERROR(WriteFramesSidecar(dir, s->info));
  std::vector<std::string> notes;
  if (tracks) notes.push_back(fmt::format("YOLO has no tracks: {} track(s) written as boxes on each frame", tracks));
  notes.push_back("YOLO keeps no attributes, occlusion or outside flags");
  return notes;
}

Result<ImportResult> ImportYolo(const std::string& dir, const ImportOptions& opt) {
  const fs::path root(dir);
  auto names = ReadLines(root / "obj.names");
  if (!names.ok()) return names.status();
  ImportResult r;
  for (const auto& n : *names)
    if (!n.empty()) r.annotations.labels.push_back({n, DefaultLabelColor(r.annotations.labels.size()), {}});
  // Frame files, numbered by the digits of their names.
  std::map<size_t, fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root / "obj_train_data", ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".txt") continue;
    const size_t digits = stem.find_last_not_of("0123456789");
    const std::string num = stem.substr(digits == std::string::npos ? 0 : digits + 1);
    if (num.empty()) return Status::BadInput(e.path().string() + ": a label file whose name has no frame number");
    files[static_cast<size_t>(std::stoull(num))] = e.path();
  }
  if (ec) return Status::BadInput(fmt::format("{}: no obj_train_data folder ({})", dir, ec.message()));
  Status side_error;
  CameraInfo cam = FolderCamera(dir, files.empty() ? 0 : files.rbegin()->first + 1, opt, &r.notes, &side_error);
  SACCADE_RETURN_IF_ERROR(side_error);
  // The layout CVAT and darknet write keeps each frame's image beside its labels
  // (obj_train_data/1.txt and 1.jpg): its size normalises that frame's boxes.
  std::map<size_t, cv::Size> image_sizes;
  std::set<std::pair<int, int>> distinct;
  for (const auto& [frame, file] : files) {
    for (const char* ext : {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp", ".JPG", ".PNG"}) {
      fs::path img = file;
      img.replace_extension(ext);
      if (!fs::exists(img)) continue;
      auto read = media::ReadImage(img.string());
      if (!read.ok()) return Status(read.status().code(), read.status().message() + " (an image beside the labels)");
      const cv::Mat& m = *read;
      image_sizes[frame] = m.size();
      distinct.insert({m.cols, m.rows});
      break;
    }
  }
  if (cam.width <= 0 && !distinct.empty()) {
    cam.width = distinct.begin()->first;
    cam.height = distinct.begin()->second;
    r.notes.push_back(fmt::format("image size {}x{} from the images beside the labels", cam.width, cam.height));
    if (distinct.size() > 1)
      r.notes.push_back(fmt::format("the images have {} sizes: each frame's boxes use its own image's, the camera "
                                    "records the first",
                                    distinct.size()));
  }
  std::vector<FrameBox> boxes;
  std::vector<double> v;
  for (const auto& [frame, file] : files) {
    auto lines = ReadLines(file);
    if (!lines.ok()) return lines.status();
    const auto own = image_sizes.find(frame);
    const double W = own != image_sizes.end() ? own->second.width : cam.width;
    const double H = own != image_sizes.end() ? own->second.height : cam.height;
    if ((W <= 0 || H <= 0) && !lines->empty())
      return Status::InvalidArgument(file.string() + ": YOLO boxes are normalised, and there is no image beside it, "
                                                     "no frames.json and no --width / --height to give its size");
    if (frame >= cam.frame_times_us.size() && !lines->empty())
      return Status::BadInput(fmt::format("{}: frame {} is beyond the {} frames of frames.json", file.string(), frame,
                                          cam.frame_times_us.size()));
    for (size_t i = 0; i < lines->size(); ++i) {
      if ((*lines)[i].find_first_not_of(" \t") == std::string::npos) continue;
      const std::string where = fmt::format("{}:{}", file.string(), i + 1);
      if (!ParseNumbers((*lines)[i], &v) || v.size() != 5)
        return Status::BadInput(where + ": expected 'class cx cy w h' (5 numbers)");
      if (!WholeIn(v[0], 0, static_cast<double>(r.annotations.labels.size()) - 1))
        return Status::BadInput(fmt::format("{}: class {} is not one of the {} in obj.names", where, v[0],
                                            r.annotations.labels.size()));
      FrameBox b;
      b.label = r.annotations.labels[static_cast<size_t>(v[0])].name;
      b.frame = frame;
      b.box = {(v[1] - v[3] / 2) * W, (v[2] - v[4] / 2) * H, v[3] * W, v[4] * H};
      boxes.push_back(b);
    }
  }
  r.annotations.objects = BuildObjects(boxes, cam.frame_times_us, cam.name, &r.annotations.labels, &r.notes);
  r.annotations.cameras.push_back(cam);
  return r;
}

Result<std::vector<std::string>> ExportMot(const Annotations& a, const std::string& dir, const ExportOptions& opt) {
  auto s = Setup(a, opt);
  if (!s.ok()) return s.status();
  const fs::path root(dir);
  SACCADE_RETURN_IF_ERROR(MakeDir(root / "gt"));
  std::vector<std::pair<std::pair<size_t, int64_t>, std::string>> rows;
  size_t attributes = 0;
  for (const auto& o : a.objects) {
    if (o.camera != s->camera) continue;
    const auto samples = SampleAtFrames(o, s->frames);
    for (size_t f = 0; f < samples.size(); ++f) {
      if (!samples[f]) continue;
      const Rect& b = samples[f]->box;
      attributes += !samples[f]->attributes.empty();
      rows.push_back({{f, o.id},
                      fmt::format("{},{},{},{},{},{},1,{},{}\n", f + 1, o.id, b.x, b.y, b.w, b.h,
                                  a.label_index(o.label) + 1, samples[f]->occluded ? 0 : 1)});
    }
  }
  std::sort(rows.begin(), rows.end());
  std::string gt, labels;
  for (const auto& r : rows) gt += r.second;
  for (const auto& l : a.labels) labels += l.name + "\n";
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically((root / "gt" / "gt.txt").string(), gt));
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically((root / "gt" / "labels.txt").string(), labels));
  SACCADE_RETURN_IF_ERROR(WriteFramesSidecar(dir, s->info));
  std::vector<std::string> notes{"MOT stores a box on every frame: keyframes come back where interpolation needs them"};
  if (attributes) notes.push_back("MOT keeps no attributes: they were not written");
  return notes;
}

Result<ImportResult> ImportMot(const std::string& path, const ImportOptions& opt) {
  // A MOT folder (gt/gt.txt), or a gt.txt itself (labels.txt beside it).
  fs::path gt = fs::is_directory(path) ? fs::path(path) / "gt" / "gt.txt" : fs::path(path);
  const fs::path root = fs::is_directory(path) ? fs::path(path) : gt.parent_path().parent_path();
  auto lines = ReadLines(gt);
  if (!lines.ok()) return lines.status();
  ImportResult r;
  if (auto names = ReadLines(gt.parent_path() / "labels.txt"); names.ok()) {
    for (const auto& n : *names)
      if (!n.empty()) r.annotations.labels.push_back({n, DefaultLabelColor(r.annotations.labels.size()), {}});
  }
  std::vector<FrameBox> boxes;
  std::vector<double> v;
  size_t max_frame = 0, ignored = 0;
  for (size_t i = 0; i < lines->size(); ++i) {
    const std::string& line = (*lines)[i];
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const std::string where = fmt::format("{}:{}", gt.string(), i + 1);
    if (!ParseNumbers(line, &v) || v.size() < 6)
      return Status::BadInput(where + ": expected 'frame, id, left, top, width, height[, conf, class, visibility]'");
    if (!WholeIn(v[0], 1, 1e15))
      return Status::BadInput(fmt::format("{}: frame {} is not a whole number from 1", where, v[0]));
    if (!WholeIn(v[1], -1e15, 1e15))
      return Status::BadInput(fmt::format("{}: id {} is not a whole number", where, v[1]));
    FrameBox b;
    b.frame = static_cast<size_t>(v[0]) - 1;
    b.track_id = static_cast<int64_t>(v[1]) < 0 ? -1 : static_cast<int64_t>(v[1]);
    b.box = {v[2], v[3], v[4], v[5]};
    // 10 columns is MOT15's detection layout (world x, y, z after conf): no class.
    const bool has_class = v.size() >= 8 && v.size() != 10 && v[7] >= 1;
    if (has_class) {
      if (!WholeIn(v[7], 1, 1e9))
        return Status::BadInput(fmt::format("{}: class {} is not a whole number from 1", where, v[7]));
      const size_t cls = static_cast<size_t>(v[7]);
      if (cls <= r.annotations.labels.size()) b.label = r.annotations.labels[cls - 1].name;
      else b.label = fmt::format("class_{}", cls);
    } else {
      b.label = "object";
    }
    if (v.size() >= 7 && v[6] == 0) {
      b.attributes["ignored"] = "true";
      ++ignored;
    }
    if (v.size() >= 9 && v.size() != 10) b.occluded = v[8] < 0.5;
    max_frame = std::max(max_frame, b.frame);
    boxes.push_back(b);
  }
  if (ignored) r.notes.push_back(fmt::format("{} row(s) with consider = 0 kept, with attribute ignored = true", ignored));
  Status side_error;
  CameraInfo cam = FolderCamera(root.string(), boxes.empty() ? 0 : max_frame + 1, opt, &r.notes, &side_error);
  SACCADE_RETURN_IF_ERROR(side_error);
  if (!boxes.empty() && max_frame >= cam.frame_times_us.size())
    return Status::BadInput(fmt::format("{}: frame {} is beyond the {} frames of frames.json", gt.string(),
                                        max_frame + 1, cam.frame_times_us.size()));
  r.annotations.objects = BuildObjects(boxes, cam.frame_times_us, cam.name, &r.annotations.labels, &r.notes);
  r.annotations.cameras.push_back(cam);
  return r;
}

}  // namespace saccade::annot
