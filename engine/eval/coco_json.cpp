#include "engine/eval/coco_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "engine/core/json_file.h"

namespace saccade::eval {

namespace {

using nlohmann::json;

std::string At(const std::string& where, const std::string& key, size_t i) {
  return where + ": " + key + "[" + std::to_string(i) + "]";
}

Status Int(const json& o, const char* key, const std::string& at, bool required, int64_t fallback, int64_t* out) {
  const auto it = o.find(key);
  if (it == o.end()) {
    if (required) return Status::BadInput(at + ": has no \"" + key + "\"");
    *out = fallback;
    return Status::Ok();
  }
  if (it->is_number_integer() || it->is_number_unsigned()) {
    *out = it->get<int64_t>();
    return Status::Ok();
  }
  if (it->is_number_float()) {  // 3.0 is read as 3, as Python compares it equal
    const double v = it->get<double>();
    if (std::floor(v) == v && std::fabs(v) < 9.0e15) {
      *out = static_cast<int64_t>(v);
      return Status::Ok();
    }
  }
  if (it->is_boolean()) {
    *out = it->get<bool>() ? 1 : 0;
    return Status::Ok();
  }
  return Status::BadInput(at + "." + key + ": expected an integer, found " + it->dump());
}

Status Number(const json& o, const char* key, const std::string& at, bool required, double fallback, double* out) {
  const auto it = o.find(key);
  if (it == o.end()) {
    if (required) return Status::BadInput(at + ": has no \"" + key + "\"");
    *out = fallback;
    return Status::Ok();
  }
  if (!it->is_number()) return Status::BadInput(at + "." + key + ": expected a number, found " + it->dump());
  *out = it->get<double>();
  if (!std::isfinite(*out)) return Status::BadInput(at + "." + key + ": not a finite number");
  return Status::Ok();
}

Status Bbox(const json& o, const std::string& at, CocoBox* b) {
  const auto it = o.find("bbox");
  if (it == o.end()) return Status::BadInput(at + ": has no \"bbox\"");
  if (!it->is_array() || it->size() != 4) return Status::BadInput(at + ".bbox: expected [x, y, w, h], found " + it->dump());
  double v[4];
  for (size_t i = 0; i < 4; ++i) {
    if (!(*it)[i].is_number()) return Status::BadInput(at + ".bbox[" + std::to_string(i) + "]: expected a number");
    v[i] = (*it)[i].get<double>();
    if (!std::isfinite(v[i])) return Status::BadInput(at + ".bbox[" + std::to_string(i) + "]: not a finite number");
  }
  *b = {v[0], v[1], v[2], v[3]};
  return Status::Ok();
}

const json* ArrayMember(const json& j, const char* key, const std::string& where, Status* st) {
  const auto it = j.find(key);
  if (it == j.end()) {
    *st = Status::BadInput(where + ": has no \"" + key + "\" list");
    return nullptr;
  }
  if (!it->is_array()) {
    *st = Status::BadInput(where + ": \"" + key + "\" is not a list");
    return nullptr;
  }
  return &*it;
}

}  // namespace

Status ParseCocoGroundTruth(const json& j, const std::string& where, CocoData* out) {
  if (!j.is_object()) return Status::BadInput(where + ": a COCO dataset is a JSON object with images, annotations and categories");
  Status st;
  const json* images = ArrayMember(j, "images", where, &st);
  if (!images) return st;
  const json* anns = ArrayMember(j, "annotations", where, &st);
  if (!anns) return st;
  const json* cats = ArrayMember(j, "categories", where, &st);
  if (!cats) return st;
  for (size_t i = 0; i < images->size(); ++i) {
    const json& im = (*images)[i];
    const std::string at = At(where, "images", i);
    if (!im.is_object()) return Status::BadInput(at + ": expected an object");
    int64_t id = 0;
    SACCADE_RETURN_IF_ERROR(Int(im, "id", at, true, 0, &id));
    out->image_ids.push_back(id);
  }
  for (size_t i = 0; i < cats->size(); ++i) {
    const json& c = (*cats)[i];
    const std::string at = At(where, "categories", i);
    if (!c.is_object()) return Status::BadInput(at + ": expected an object");
    int64_t id = 0;
    SACCADE_RETURN_IF_ERROR(Int(c, "id", at, true, 0, &id));
    out->category_ids.push_back(id);
    const auto name = c.find("name");
    out->category_names.push_back(name != c.end() && name->is_string() ? name->get<std::string>() : std::to_string(id));
  }
  for (size_t i = 0; i < anns->size(); ++i) {
    const json& a = (*anns)[i];
    const std::string at = At(where, "annotations", i);
    if (!a.is_object()) return Status::BadInput(at + ": expected an object");
    CocoGt g;
    int64_t crowd = 0;
    SACCADE_RETURN_IF_ERROR(Int(a, "id", at, true, 0, &g.id));
    SACCADE_RETURN_IF_ERROR(Int(a, "image_id", at, true, 0, &g.image_id));
    SACCADE_RETURN_IF_ERROR(Int(a, "category_id", at, true, 0, &g.category_id));
    SACCADE_RETURN_IF_ERROR(Bbox(a, at, &g.bbox));
    SACCADE_RETURN_IF_ERROR(Number(a, "area", at, false, g.bbox.w * g.bbox.h, &g.area));
    SACCADE_RETURN_IF_ERROR(Int(a, "iscrowd", at, false, 0, &crowd));
    g.iscrowd = crowd != 0;
    out->gt.push_back(g);
  }
  return Status::Ok();
}

Result<CocoData> ReadCocoGroundTruth(const std::string& path) {
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  CocoData d;
  const Status st = ParseCocoGroundTruth(*j, path, &d);
  if (!st.ok()) return st;
  return d;
}

Status ParseCocoDetections(const json& j, const std::string& where, CocoData* out) {
  const json* list = &j;
  std::string key = "results";
  if (j.is_object()) {
    Status st;
    list = ArrayMember(j, "annotations", where, &st);
    if (!list) return st;
    key = "annotations";
  } else if (!j.is_array()) {
    return Status::BadInput(where + ": detections are a list of {image_id, category_id, bbox, score} or a COCO dict");
  }
  for (size_t i = 0; i < list->size(); ++i) {
    const json& a = (*list)[i];
    const std::string at = At(where, key, i);
    if (!a.is_object()) return Status::BadInput(at + ": expected an object");
    CocoDt d;
    SACCADE_RETURN_IF_ERROR(Int(a, "image_id", at, true, 0, &d.image_id));
    SACCADE_RETURN_IF_ERROR(Int(a, "category_id", at, true, 0, &d.category_id));
    SACCADE_RETURN_IF_ERROR(Bbox(a, at, &d.bbox));
    SACCADE_RETURN_IF_ERROR(Number(a, "score", at, false, 1.0, &d.score));
    out->dt.push_back(d);
  }
  return Status::Ok();
}

Status ReadCocoDetections(const std::string& path, CocoData* out) {
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  return ParseCocoDetections(*j, path, out);
}

json CocoDataJson(const CocoData& data, const json& extra) {
  json j = extra.is_object() ? extra : json::object();
  json images = json::array(), cats = json::array(), anns = json::array(), dets = json::array();
  for (int64_t id : data.image_ids) images.push_back({{"id", id}});
  for (size_t i = 0; i < data.category_ids.size(); ++i)
    cats.push_back({{"id", data.category_ids[i]},
                    {"name", i < data.category_names.size() ? data.category_names[i] : std::to_string(data.category_ids[i])}});
  for (const CocoGt& g : data.gt)
    anns.push_back({{"id", g.id}, {"image_id", g.image_id}, {"category_id", g.category_id},
                    {"bbox", {g.bbox.x, g.bbox.y, g.bbox.w, g.bbox.h}}, {"area", g.area}, {"iscrowd", g.iscrowd ? 1 : 0}});
  for (const CocoDt& d : data.dt)
    dets.push_back({{"image_id", d.image_id}, {"category_id", d.category_id},
                    {"bbox", {d.bbox.x, d.bbox.y, d.bbox.w, d.bbox.h}}, {"score", d.score}});
  j["images"] = std::move(images);
  j["categories"] = std::move(cats);
  j["annotations"] = std::move(anns);
  j["detections"] = std::move(dets);
  return j;
}

Result<CocoData> ReadCocoData(const std::string& path, json* whole) {
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  CocoData d;
  SACCADE_RETURN_IF_ERROR(ParseCocoGroundTruth(*j, path, &d));
  if (!j->contains("detections")) return Status::BadInput(path + ": no \"detections\" list");
  SACCADE_RETURN_IF_ERROR(ParseCocoDetections((*j)["detections"], path, &d));
  if (whole) *whole = std::move(j).value();
  return d;
}

void AppendCocoData(const CocoData& part, CocoData* pooled) {
  int64_t next_image = 1, next_gt = 1;
  for (int64_t id : pooled->image_ids) next_image = std::max(next_image, id + 1);
  for (const CocoGt& g : pooled->gt) next_gt = std::max(next_gt, g.id + 1);
  std::map<int64_t, int64_t> image_of;
  for (int64_t id : part.image_ids) {
    image_of[id] = next_image;
    pooled->image_ids.push_back(next_image++);
  }
  for (size_t i = 0; i < part.category_ids.size(); ++i) {
    if (std::find(pooled->category_ids.begin(), pooled->category_ids.end(), part.category_ids[i]) != pooled->category_ids.end())
      continue;
    pooled->category_ids.push_back(part.category_ids[i]);
    pooled->category_names.push_back(i < part.category_names.size() ? part.category_names[i] : std::string());
  }
  for (CocoGt g : part.gt) {
    g.image_id = image_of.count(g.image_id) ? image_of[g.image_id] : -g.image_id;  // unlisted image: stays unmatched
    g.id = next_gt++;
    pooled->gt.push_back(g);
  }
  for (CocoDt d : part.dt) {
    auto it = image_of.find(d.image_id);
    if (it == image_of.end()) continue;  // on no image of its part: pycocotools would refuse it, pooling drops it
    d.image_id = it->second;
    pooled->dt.push_back(d);
  }
}

Result<std::vector<double>> ParseIouThresholds(const std::string& spec) {
  auto number = [&](const std::string& s, double* v) {
    size_t used = 0;
    try {
      *v = std::stod(s, &used);
    } catch (const std::exception&) {
      return false;
    }
    return used == s.size() && *v > 0 && *v <= 1;
  };
  std::vector<double> out;
  if (spec.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(spec);
    for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
    double lo = 0, step = 0, hi = 0;
    if (parts.size() != 3 || !number(parts[0], &lo) || !number(parts[1], &step) || !number(parts[2], &hi) || hi < lo)
      return Status::InvalidArgument("--iou " + spec + ": expected FROM:STEP:TO with thresholds in (0, 1], e.g. 0.5:0.05:0.95");
    const int n = static_cast<int>(std::lround((hi - lo) / step)) + 1;  // as pycocotools' np.round((.95 - .5) / .05) + 1
    if (n < 1 || n > 1000) return Status::InvalidArgument("--iou " + spec + ": the range gives too many thresholds");
    return NumpyLinspace(lo, hi, n);
  }
  std::stringstream ss(spec);
  for (std::string p; std::getline(ss, p, ',');) {
    double v = 0;
    if (!number(p, &v)) return Status::InvalidArgument("--iou: '" + p + "' is not a threshold in (0, 1]");
    out.push_back(v);
  }
  if (out.empty()) return Status::InvalidArgument("--iou: no thresholds given");
  return out;
}

json CocoEvaluationJson(const CocoEvaluation& ev, const CocoData& data) {
  static const char* kNames[12] = {"AP", "AP50", "AP75", "APs", "APm", "APl", "AR1", "AR10", "AR100", "ARs", "ARm", "ARl"};
  json j = json::object();
  for (size_t i = 0; i < 12; ++i) j[kNames[i]] = ev.stats[i];
  auto key = [](double t) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", t);
    return std::string(b);
  };
  json per_iou = json::object();
  for (size_t t = 0; t < ev.T; ++t) per_iou[key(ev.params.iou_thrs[t])] = ev.ApAtIou(t);
  j["per_iou"] = per_iou;
  json cats = json::array();
  for (size_t k = 0; k < ev.K; ++k) {
    json c = {{"id", ev.category_ids[k]}, {"AP", ev.ApOfCategory(k)}};
    for (size_t i = 0; i < data.category_ids.size(); ++i)
      if (data.category_ids[i] == ev.category_ids[k] && i < data.category_names.size()) c["name"] = data.category_names[i];
    json pi = json::object();
    for (size_t t = 0; t < ev.T; ++t) pi[key(ev.params.iou_thrs[t])] = ev.ApOfCategoryAtIou(k, t);
    c["per_iou"] = pi;
    cats.push_back(c);
  }
  j["per_category"] = cats;
  j["max_dets"] = ev.params.max_dets;
  return j;
}

}  // namespace saccade::eval
