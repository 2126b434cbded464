// COCO 1.0 detection JSON, as CVAT writes it: one image per frame of the
// camera (ids from 1), one annotation per visible box with area = w * h, and
// CVAT's "attributes" (occluded, track_id, keyframe, then the label's own).
// Saccade adds each image's time (t_us) and the camera's name; readers of
// COCO ignore both.
#include <algorithm>
#include <fmt/format.h>

#include "engine/annot/formats.h"
#include "engine/annot/frame_sampling.h"
#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"

namespace saccade::annot {

using nlohmann::json;

Result<std::vector<std::string>> ExportCoco(const Annotations& a, const std::string& path, const ExportOptions& opt) {
  auto cam = ExportCamera(a, opt.camera);
  if (!cam.ok()) return cam.status();
  SACCADE_RETURN_IF_ERROR(CheckImageSize(a, *cam, "COCO"));
  const std::vector<int64_t> frames = FrameTimes(a, *cam);
  const CameraInfo* info = a.camera(*cam);
  json images = json::array(), categories = json::array(), anns = json::array();
  for (size_t i = 0; i < frames.size(); ++i)
    images.push_back({{"id", i + 1}, {"width", info->width}, {"height", info->height},
                      {"file_name", fmt::format("frame_{:06d}.png", i)}, {"license", 0}, {"flickr_url", ""},
                      {"coco_url", ""}, {"date_captured", 0}, {"t_us", frames[i]}});
  for (size_t i = 0; i < a.labels.size(); ++i)
    categories.push_back({{"id", i + 1}, {"name", a.labels[i].name}, {"supercategory", ""}});
  std::vector<std::string> notes;
  size_t n = 0, other_camera = 0;
  bool flags = false;
  for (const auto& o : a.objects) {
    if (o.camera != *cam) {
      ++other_camera;
      continue;
    }
    flags = flags || o.locked || o.hidden || o.z_order != 0;
    const auto samples = SampleAtFrames(o, frames);
    for (size_t f = 0; f < samples.size(); ++f) {
      if (!samples[f]) continue;
      const Rect& b = samples[f]->box;
      json attrs = {{"occluded", samples[f]->occluded}};
      if (o.kind == ObjectKind::kTrack) {
        attrs["track_id"] = o.id;
        attrs["keyframe"] = samples[f]->keyframe;
      }
      for (const auto& [k, v] : samples[f]->attributes) attrs[k] = v;
      anns.push_back({{"id", ++n}, {"image_id", f + 1}, {"category_id", a.label_index(o.label) + 1},
                      {"segmentation", json::array()}, {"area", b.w * b.h}, {"bbox", {b.x, b.y, b.w, b.h}},
                      {"iscrowd", 0}, {"attributes", attrs}});
    }
  }
  json j = {{"licenses", json::array({{{"name", ""}, {"id", 0}, {"url", ""}}})},
            {"info", {{"contributor", ""}, {"date_created", ""}, {"description", ""}, {"url", ""}, {"version", ""},
                      {"year", ""}}},
            {"categories", categories}, {"images", images}, {"annotations", anns}, {"saccade_camera", *cam}};
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically(path, DumpJson(j, 1) + "\n"));
  if (other_camera) notes.push_back(fmt::format("{} object(s) on other cameras not written", other_camera));
  if (flags) notes.push_back("lock, hide and z-order are not part of COCO and were not written");
  notes.push_back("COCO keeps attribute values but not their specifications (type, mutable, choices)");
  return notes;
}

namespace {

std::string ValueText(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return DumpJson(v);
}

}  // namespace

Result<ImportResult> ImportCoco(const std::string& path, const ImportOptions& opt) {
  auto parsed = ReadJsonFile(path);
  if (!parsed.ok()) return parsed.status();
  const json& j = *parsed;
  if (!j.is_object()) return Status::BadInput(path + ": a COCO dataset is a JSON object with images and annotations");
  for (const char* key : {"images", "annotations", "categories"})
    if (!j.contains(key) || !j[key].is_array())
      return Status::BadInput(fmt::format("{}: '{}' is missing or not an array", path, key));
  ImportResult r;
  // Images, in time order when they carry times, else in id order.
  struct Image {
    int64_t id, t_us;
    int width, height;
  };
  std::vector<Image> images;
  bool have_times = true;
  for (size_t i = 0; i < j["images"].size(); ++i) {
    const json& im = j["images"][i];
    const std::string where = fmt::format("{}: images[{}]", path, i);
    if (!im.is_object() || !im.contains("id") || !im["id"].is_number_integer())
      return Status::BadInput(where + ": expected an object with an integer id");
    Image x{im["id"].get<int64_t>(), 0, 0, 0};
    if (im.contains("t_us") && im["t_us"].is_number_integer()) x.t_us = im["t_us"].get<int64_t>();
    else have_times = false;
    if (im.contains("width") && im["width"].is_number_integer()) x.width = im["width"].get<int>();
    if (im.contains("height") && im["height"].is_number_integer()) x.height = im["height"].get<int>();
    images.push_back(x);
  }
  std::stable_sort(images.begin(), images.end(), [&](const Image& a, const Image& b) {
    return have_times ? a.t_us < b.t_us : a.id < b.id;
  });
  std::map<int64_t, size_t> frame_of;
  std::vector<int64_t> frames;
  for (size_t i = 0; i < images.size(); ++i) {
    if (!frame_of.emplace(images[i].id, i).second)
      return Status::BadInput(fmt::format("{}: image id {} is listed twice", path, images[i].id));
    frames.push_back(have_times ? images[i].t_us : static_cast<int64_t>(i) * opt.frame_period_us);
    if (i > 0 && frames[i] == frames[i - 1])
      return Status::BadInput(fmt::format("{}: images {} and {} have the same t_us", path, images[i - 1].id, images[i].id));
  }
  if (!have_times && !images.empty())
    r.notes.push_back(fmt::format("images carry no t_us: image k (in id order) placed at k x {} us", opt.frame_period_us));

  std::map<int64_t, std::string> category;
  std::vector<std::pair<int64_t, std::string>> cats;
  for (size_t i = 0; i < j["categories"].size(); ++i) {
    const json& c = j["categories"][i];
    if (!c.is_object() || !c.contains("id") || !c["id"].is_number_integer() || !c.contains("name") ||
        !c["name"].is_string())
      return Status::BadInput(fmt::format("{}: categories[{}]: expected an integer id and a name", path, i));
    category[c["id"].get<int64_t>()] = c["name"].get<std::string>();
    cats.emplace_back(c["id"].get<int64_t>(), c["name"].get<std::string>());
  }
  std::sort(cats.begin(), cats.end());
  for (const auto& [id, name] : cats)
    if (!r.annotations.label(name)) r.annotations.labels.push_back({name, DefaultLabelColor(r.annotations.labels.size()), {}});

  std::vector<FrameBox> boxes;
  bool segmentation = false;
  for (size_t i = 0; i < j["annotations"].size(); ++i) {
    const json& an = j["annotations"][i];
    const std::string where = fmt::format("{}: annotations[{}]", path, i);
    if (!an.is_object()) return Status::BadInput(where + ": expected an object");
    if (!an.contains("image_id") || !an["image_id"].is_number_integer())
      return Status::BadInput(where + ".image_id: expected an integer");
    auto f = frame_of.find(an["image_id"].get<int64_t>());
    if (f == frame_of.end())
      return Status::BadInput(fmt::format("{}.image_id: image {} is not in images", where, an["image_id"].get<int64_t>()));
    if (!an.contains("category_id") || !an["category_id"].is_number_integer())
      return Status::BadInput(where + ".category_id: expected an integer");
    auto c = category.find(an["category_id"].get<int64_t>());
    if (c == category.end())
      return Status::BadInput(
          fmt::format("{}.category_id: category {} is not in categories", where, an["category_id"].get<int64_t>()));
    const json* bbox = an.contains("bbox") ? &an["bbox"] : nullptr;
    if (!bbox || !bbox->is_array() || bbox->size() != 4 ||
        !std::all_of(bbox->begin(), bbox->end(), [](const json& v) { return v.is_number(); }))
      return Status::BadInput(where + ".bbox: expected 4 numbers [x, y, w, h]");
    FrameBox b;
    b.label = c->second;
    b.frame = f->second;
    b.box = {(*bbox)[0].get<double>(), (*bbox)[1].get<double>(), (*bbox)[2].get<double>(), (*bbox)[3].get<double>()};
    if (an.contains("segmentation") && an["segmentation"].is_array() && !an["segmentation"].empty()) segmentation = true;
    if (an.contains("attributes") && an["attributes"].is_object()) {
      for (auto it = an["attributes"].begin(); it != an["attributes"].end(); ++it) {
        if (it.key() == "occluded") b.occluded = it->is_boolean() ? it->get<bool>() : ValueText(*it) == "true";
        else if (it.key() == "keyframe") b.keyframe = it->is_boolean() ? it->get<bool>() : ValueText(*it) == "true";
        else if (it.key() == "track_id" && it->is_number_integer()) b.track_id = it->get<int64_t>();
        else b.attributes[it.key()] = ValueText(*it);
      }
    }
    boxes.push_back(std::move(b));
  }
  if (segmentation) r.notes.push_back("segmentations are not boxes and were not imported (their bbox was)");
  std::string camera = opt.camera;
  if (camera.empty() && j.contains("saccade_camera") && j["saccade_camera"].is_string())
    camera = j["saccade_camera"].get<std::string>();
  if (camera.empty()) camera = "event";
  CameraInfo cam{camera, images.empty() ? 0 : images.front().width, images.empty() ? 0 : images.front().height, frames};
  r.annotations.objects = BuildObjects(boxes, frames, camera, &r.annotations.labels, &r.notes);
  r.annotations.cameras.push_back(cam);
  return r;
}

}  // namespace saccade::annot
