#include "engine/ttc/box_track.h"

#include <algorithm>
#include <map>
#include <sstream>

namespace saccade::ttc {

Rect Rect::shrunk(double f) const {
  const double dx = f * width(), dy = f * height();
  return {x0 + dx, y0 + dy, x1 - dx, y1 - dy};
}

Result<Rect> ParseRect(const std::string& text) {
  std::stringstream ss(text);
  Rect r;
  char c1 = 0, c2 = 0, c3 = 0;
  if (!(ss >> r.x0 >> c1 >> r.y0 >> c2 >> r.x1 >> c3 >> r.y1) || c1 != ',' || c2 != ',' || c3 != ',' || !ss.eof())
    return Status::InvalidArgument("box '" + text + "' is not x0,y0,x1,y1");
  if (!(r.x1 > r.x0 && r.y1 > r.y0))
    return Status::InvalidArgument("box '" + text + "' is empty: it needs x1 > x0 and y1 > y0");
  return r;
}

BoxTrack BoxTrack::Fixed(const Rect& r) {
  BoxTrack t;
  t.fixed_ = r;
  return t;
}

Result<BoxTrack> BoxTrack::FromBoxes(const std::vector<io::Box>& boxes, const std::string& camera, int64_t track_id) {
  const auto matches = [&](const io::Box& b) { return camera.empty() || b.camera.empty() || b.camera == camera; };
  if (track_id < 0) {
    std::map<int64_t, std::pair<size_t, double>> stats;
    for (const auto& b : boxes)
      if (matches(b)) {
        auto& s = stats[b.track_id];
        ++s.first;
        s.second += b.w * b.h;
      }
    if (stats.empty()) return Status::InvalidArgument("no boxes" + (camera.empty() ? std::string() : " in the " + camera + " camera"));
    auto best = stats.begin();
    for (auto it = stats.begin(); it != stats.end(); ++it)
      if (it->second.first > best->second.first ||
          (it->second.first == best->second.first && it->second.second > best->second.second))
        best = it;
    track_id = best->first;
  }
  BoxTrack t;
  t.track_id_ = track_id;
  std::vector<const io::Box*> mine;
  for (const auto& b : boxes)
    if (matches(b) && b.track_id == track_id) mine.push_back(&b);
  if (mine.empty()) return Status::InvalidArgument("no boxes of track " + std::to_string(track_id) +
                                                   (camera.empty() ? std::string() : " in the " + camera + " camera"));
  std::stable_sort(mine.begin(), mine.end(), [](const io::Box* a, const io::Box* b) { return a->t_us < b->t_us; });
  for (const io::Box* b : mine) {
    if (!t.t_us_.empty() && t.t_us_.back() == b->t_us) continue;
    t.t_us_.push_back(b->t_us);
    t.rects_.push_back({b->x, b->y, b->x + b->w, b->y + b->h});
  }
  return t;
}

std::optional<Rect> BoxTrack::at(int64_t t, int64_t tolerance_us) const {
  if (fixed_) return fixed_;
  if (t_us_.empty() || t < t_us_.front() - tolerance_us || t > t_us_.back() + tolerance_us) return std::nullopt;
  const auto it = std::lower_bound(t_us_.begin(), t_us_.end(), t);
  if (it == t_us_.begin()) return rects_.front();
  if (it == t_us_.end()) return rects_.back();
  const size_t k = static_cast<size_t>(it - t_us_.begin());
  if (t_us_[k] == t) return rects_[k];
  if (t_us_[k] - t_us_[k - 1] > 4 * tolerance_us) return std::nullopt;  // a gap in the track
  const double w = static_cast<double>(t - t_us_[k - 1]) / static_cast<double>(t_us_[k] - t_us_[k - 1]);
  const Rect& a = rects_[k - 1];
  const Rect& b = rects_[k];
  return Rect{a.x0 + w * (b.x0 - a.x0), a.y0 + w * (b.y0 - a.y0), a.x1 + w * (b.x1 - a.x1), a.y1 + w * (b.y1 - a.y1)};
}

}  // namespace saccade::ttc
