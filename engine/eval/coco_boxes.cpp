#include "engine/eval/coco_boxes.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <iterator>
#include <map>

namespace saccade::eval {

CocoData CocoFromTimedBoxes(const std::vector<io::Box>& gt, const std::vector<io::Box>& dt, const TimedCocoOptions& opt) {
  auto wanted = [&](const io::Box& b) { return opt.camera.empty() || b.camera.empty() || b.camera == opt.camera; };
  CocoData d;
  std::map<std::string, int64_t> cats;
  std::vector<int64_t> times;
  for (const io::Box& b : gt)
    if (wanted(b)) {
      cats.emplace(b.label, 0);
      times.push_back(b.t_us);
    }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  int64_t next = 1;
  for (auto& [name, id] : cats) {
    id = next++;
    d.category_ids.push_back(id);
    d.category_names.push_back(name);
  }
  for (size_t i = 0; i < times.size(); ++i) d.image_ids.push_back(static_cast<int64_t>(i) + 1);
  auto image_of = [&](int64_t t) {
    return static_cast<int64_t>(std::lower_bound(times.begin(), times.end(), t) - times.begin()) + 1;
  };
  int64_t gt_id = 1;
  for (const io::Box& b : gt) {
    if (!wanted(b)) continue;
    d.gt.push_back({gt_id++, image_of(b.t_us), cats[b.label], {b.x, b.y, b.w, b.h}, b.w * b.h, false});
  }
  for (const io::Box& b : dt) {
    if (!wanted(b)) continue;
    const auto c = cats.find(b.label);
    if (c == cats.end()) continue;
    auto lo = std::lower_bound(times.begin(), times.end(), b.t_us - opt.time_tol_us);
    for (auto it = lo; it != times.end() && *it <= b.t_us + opt.time_tol_us; ++it)
      d.dt.push_back({static_cast<int64_t>(it - times.begin()) + 1, c->second, {b.x, b.y, b.w, b.h}, b.score});
  }
  return d;
}

CocoData CocoFromFrames(const std::vector<int64_t>& frame_t_us, const std::vector<io::Box>& gt,
                        const std::vector<io::Box>& dt, const FrameCocoOptions& opt) {
  auto wanted = [&](const io::Box& b) { return opt.camera.empty() || b.camera.empty() || b.camera == opt.camera; };
  auto label = [&](const io::Box& b) { return opt.class_agnostic ? std::string("object") : b.label; };
  std::vector<int64_t> times = frame_t_us;
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  // GT boxes grouped by time, for the nearest-time lookup.
  std::map<int64_t, std::vector<const io::Box*>> gt_at;
  for (const io::Box& b : gt)
    if (wanted(b)) gt_at[b.t_us].push_back(&b);
  CocoData d;
  std::map<std::string, int64_t> cats;
  for (const auto& [t, boxes] : gt_at)
    for (const io::Box* b : boxes) cats.emplace(label(*b), 0);
  int64_t next = 1;
  for (auto& [name, id] : cats) {
    id = next++;
    d.category_ids.push_back(id);
    d.category_names.push_back(name);
  }
  int64_t gt_id = 1;
  for (size_t i = 0; i < times.size(); ++i) {
    const int64_t image = static_cast<int64_t>(i) + 1, t = times[i];
    d.image_ids.push_back(image);
    if (gt_at.empty()) continue;
    auto it = gt_at.lower_bound(t);
    if (it == gt_at.end() || (it != gt_at.begin() && t - std::prev(it)->first <= it->first - t)) it = std::prev(it);
    if (std::llabs(it->first - t) > opt.gt_tol_us) continue;
    for (const io::Box* b : it->second)
      d.gt.push_back({gt_id++, image, cats[label(*b)], {b->x, b->y, b->w, b->h}, b->w * b->h,
                      b->visibility < opt.min_visibility});
  }
  for (const io::Box& b : dt) {
    if (!wanted(b)) continue;
    const auto it = std::lower_bound(times.begin(), times.end(), b.t_us);
    if (it == times.end() || *it != b.t_us) continue;
    const auto c = cats.find(label(b));
    if (c == cats.end()) continue;
    d.dt.push_back({static_cast<int64_t>(it - times.begin()) + 1, c->second, {b.x, b.y, b.w, b.h}, b.score});
  }
  return d;
}

namespace {

// Per box of `gt`: whether its track moves at least min_speed_px_s on average
// over its life (boxes outside tracks count as moving).
std::vector<bool> MovingMask(const std::vector<io::Box>& gt, double min_speed_px_s) {
  struct Span {
    int64_t t0 = INT64_MAX, t1 = INT64_MIN;
    double path = 0, lx = 0, ly = 0;
    bool seen = false;
  };
  std::map<std::pair<std::string, int64_t>, Span> spans;  // (camera, track)
  std::vector<size_t> order(gt.size());
  for (size_t i = 0; i < gt.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return gt[a].t_us < gt[b].t_us; });
  for (size_t i : order) {
    const io::Box& b = gt[i];
    if (b.track_id < 0) continue;
    Span& s = spans[{b.camera, b.track_id}];
    const double cx = b.x + b.w / 2, cy = b.y + b.h / 2;
    if (s.seen) s.path += std::hypot(cx - s.lx, cy - s.ly);
    s.lx = cx, s.ly = cy, s.seen = true;
    s.t0 = std::min(s.t0, b.t_us), s.t1 = std::max(s.t1, b.t_us);
  }
  std::vector<bool> moving(gt.size(), true);
  for (size_t i = 0; i < gt.size(); ++i) {
    if (gt[i].track_id < 0) continue;
    const Span& s = spans[{gt[i].camera, gt[i].track_id}];
    const double dur = static_cast<double>(s.t1 - s.t0) * 1e-6;
    moving[i] = dur > 0 && s.path / dur >= min_speed_px_s;
  }
  return moving;
}

}  // namespace

std::vector<io::Box> MovingBoxes(const std::vector<io::Box>& gt, double min_speed_px_s) {
  const std::vector<bool> moving = MovingMask(gt, min_speed_px_s);
  std::vector<io::Box> out;
  for (size_t i = 0; i < gt.size(); ++i)
    if (moving[i]) out.push_back(gt[i]);
  return out;
}

std::vector<io::Box> StaticBoxesAsCrowd(const std::vector<io::Box>& gt, double min_speed_px_s) {
  const std::vector<bool> moving = MovingMask(gt, min_speed_px_s);
  std::vector<io::Box> out = gt;
  for (size_t i = 0; i < gt.size(); ++i)
    if (!moving[i]) out[i].visibility = 0;
  return out;
}

}  // namespace saccade::eval
