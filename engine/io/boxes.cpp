#include "engine/io/boxes.h"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <iomanip>

#include "engine/core/atomic_file.h"
#include "engine/core/mapped_file.h"
#include "engine/io/csv_table.h"
#include "engine/io/npy.h"
#include "engine/io/reader.h"
#include "engine/io/sensors.h"

namespace saccade::io {

Result<std::vector<Box>> ReadBoxesCsv(const std::string& path) {
  auto t = CsvTable::Read(path, {"t_us", "track_id", "class", "x", "y", "w", "h", "score"});
  if (!t.ok()) return t.status();
  auto tc = FindTimeColumn(*t);
  if (!tc.ok()) return tc.status();
  std::vector<int> cols;
  for (const auto& names : std::vector<std::vector<std::string>>{{"x"}, {"y"}, {"w", "width"}, {"h", "height"}}) {
    auto c = t->require(names);
    if (!c.ok()) return c.status();
    cols.push_back(*c);
  }
  const int track = t->column({"track_id", "track", "id"});
  const int label = t->column({"class", "label", "class_id", "category"});
  const int score = t->column({"score", "confidence", "class_confidence"});
  const int camera = t->column({"camera"});
  const int visibility = t->column({"visibility"});
  std::vector<Box> out;
  out.reserve(t->rows());
  for (size_t r = 0; r < t->rows(); ++r) {
    Box b;
    auto v = t->number(r, tc->col);
    if (!v.ok()) return v.status();
    // llround outside int64 gives an unspecified value: refuse it, naming the line.
    const double t_us = *v * tc->to_us;
    if (!(std::fabs(t_us) < 9.2e18))
      return Status::BadInput(fmt::format("{}: line {}: time {} us is outside the int64 range", path, t->line(r), t_us));
    b.t_us = std::llround(t_us);
    double xywh[4];
    for (int k = 0; k < 4; ++k) {
      auto n = t->number(r, cols[k]);
      if (!n.ok()) return n.status();
      xywh[k] = *n;
    }
    b.x = xywh[0], b.y = xywh[1], b.w = xywh[2], b.h = xywh[3];
    if (b.w < 0 || b.h < 0)
      return Status::BadInput(path + ": line " + std::to_string(t->line(r)) + ": negative box size");
    if (track >= 0) {
      auto n = t->number(r, track);
      if (!n.ok()) return n.status();
      if (!(std::fabs(*n) < 9.2e18))
        return Status::BadInput(fmt::format("{}: line {}: track id {} is outside the int64 range", path, t->line(r), *n));
      b.track_id = std::llround(*n);
    }
    if (label >= 0) b.label = t->text(r, label);
    if (score >= 0) {
      auto n = t->number(r, score);
      if (!n.ok()) return n.status();
      b.score = *n;
    }
    if (camera >= 0) b.camera = t->text(r, camera);
    if (visibility >= 0) {
      auto n = t->number(r, visibility);
      if (!n.ok()) return n.status();
      if (!(*n >= 0 && *n <= 1))
        return Status::BadInput(path + ": line " + std::to_string(t->line(r)) + ": visibility outside [0, 1]");
      b.visibility = *n;
    }
    out.push_back(std::move(b));
  }
  return out;
}

Status WriteBoxesCsv(const std::string& path, const std::vector<Box>& boxes) {
  std::ostringstream f;
  const bool vis = std::any_of(boxes.begin(), boxes.end(), [](const Box& b) { return b.visibility != 1.0; });
  f << "t_us,track_id,class,x,y,w,h,score,camera" << (vis ? ",visibility\n" : "\n") << std::setprecision(10);
  for (const auto& b : boxes) {
    f << b.t_us << ',' << b.track_id << ',' << b.label << ',' << b.x << ',' << b.y << ',' << b.w << ',' << b.h << ','
      << b.score << ',' << b.camera;
    if (vis) f << ',' << b.visibility;
    f << '\n';
  }
  return WriteFileAtomically(path, f.str());
}

Result<std::vector<Box>> ReadBoxesNpy(const std::string& path) {
  auto file = MappedFile::Open(path);
  if (!file.ok()) return file.status();
  auto h = ParseNpyHeader((*file)->data(), (*file)->size());
  if (!h.ok()) return h.status().WithContext(path);
  if (!h->structured) return Status::BadInput(path + ": box files are structured arrays");
  const NpyField* t = h->find({"t", "ts"});
  const NpyField* x = h->find({"x"});
  const NpyField* y = h->find({"y"});
  const NpyField* w = h->find({"w"});
  const NpyField* hh = h->find({"h"});
  const NpyField* cls = h->find({"class_id"});
  const NpyField* track = h->find({"track_id"});
  const NpyField* conf = h->find({"class_confidence", "confidence"});
  if (!t || !x || !y || !w || !hh)
    return Status::BadInput(path + ": box array needs fields t (or ts), x, y, w, h");
  std::vector<Box> out;
  out.reserve(h->rows);
  const uint8_t* base = (*file)->data() + h->data_offset;
  for (uint64_t i = 0; i < h->rows; ++i) {
    const uint8_t* r = base + i * h->record_bytes;
    Box b;
    if (NpyIsFloat(t->type) && !std::isfinite(NpyReadDouble(r + t->offset, t->type)))
      return Status::BadInput(path + ": row " + std::to_string(i) + ": time is not a finite number");
    b.t_us = NpyReadInt(r + t->offset, t->type);
    b.x = NpyReadDouble(r + x->offset, x->type);
    b.y = NpyReadDouble(r + y->offset, y->type);
    b.w = NpyReadDouble(r + w->offset, w->type);
    b.h = NpyReadDouble(r + hh->offset, hh->type);
    if (cls) b.label = std::to_string(NpyReadInt(r + cls->offset, cls->type));
    if (track) b.track_id = NpyReadInt(r + track->offset, track->type);
    if (conf) b.score = NpyReadDouble(r + conf->offset, conf->type);
    b.camera = "event";
    out.push_back(std::move(b));
  }
  return out;
}

Status WriteBoxesNpy(const std::string& path, const std::vector<Box>& boxes) {
  // numpy writes the aligned BBOX_DTYPE with its 4 trailing pad bytes as a nameless void field.
  std::string s = FormatNpyHeader({{"t", "<i8"}, {"x", "<f4"}, {"y", "<f4"}, {"w", "<f4"}, {"h", "<f4"},
                                   {"class_id", "<u4"}, {"track_id", "<u4"}, {"class_confidence", "<f4"},
                                   {"", "|V4"}},
                                  boxes.size());
  for (const auto& b : boxes) {
    char rec[40] = {0};
    const int64_t t = b.t_us;
    const float f[4] = {static_cast<float>(b.x), static_cast<float>(b.y), static_cast<float>(b.w),
                        static_cast<float>(b.h)};
    const uint32_t cls = static_cast<uint32_t>(std::strtoul(b.label.c_str(), nullptr, 10));
    const uint32_t track = b.track_id < 0 ? 0 : static_cast<uint32_t>(b.track_id);
    const float conf = static_cast<float>(b.score);
    std::memcpy(rec, &t, 8);
    std::memcpy(rec + 8, f, 16);
    std::memcpy(rec + 24, &cls, 4);
    std::memcpy(rec + 28, &track, 4);
    std::memcpy(rec + 32, &conf, 4);
    s.append(rec, 40);
  }
  return WriteFileAtomically(path, s);
}

std::vector<Box> BoxesNear(const std::vector<Box>& all, int64_t t, const std::string& camera, int64_t tolerance) {
  const auto matches = [&](const Box& b) { return camera.empty() || b.camera.empty() || b.camera == camera; };
  int64_t best = INT64_MAX;
  for (const auto& b : all)
    if (matches(b) && (best == INT64_MAX || std::llabs(b.t_us - t) < std::llabs(best - t))) best = b.t_us;
  std::vector<Box> out;
  if (best == INT64_MAX || std::llabs(best - t) > tolerance) return out;
  for (const auto& b : all)
    if (b.t_us == best && matches(b)) out.push_back(b);
  return out;
}

Result<std::vector<Box>> ReadBoxes(const std::string& path) {
  const std::string ext = LowerExtension(path);
  if (ext == ".npy") return ReadBoxesNpy(path);
  return ReadBoxesCsv(path);
}

}  // namespace saccade::io
