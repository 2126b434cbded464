// The target's box over time, in one camera: from a fixed rectangle, or from one
// track of a boxes file (ground truth, annotations or detections), linearly
// interpolated between its box times.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/boxes.h"

namespace saccade::ttc {

struct Rect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  bool contains(double x, double y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  // Shrunk by `fraction` of its width / height on every side (negative grows).
  Rect shrunk(double fraction) const;
};

// "x0,y0,x1,y1".
Result<Rect> ParseRect(const std::string& text);

class BoxTrack {
 public:
  BoxTrack() = default;
  static BoxTrack Fixed(const Rect& r);
  // The boxes of `track_id` seen by `camera` ("" or boxes without a camera match any).
  // track_id < 0 picks the track with the most boxes (ties: the larger mean area).
  static Result<BoxTrack> FromBoxes(const std::vector<io::Box>& boxes, const std::string& camera, int64_t track_id);

  bool empty() const { return !fixed_ && t_us_.empty(); }
  int64_t track_id() const { return track_id_; }
  // The box at t: interpolated between neighbouring box times; none before the
  // first or after the last box (by more than `tolerance_us`).
  std::optional<Rect> at(int64_t t_us, int64_t tolerance_us = 50000) const;
  const std::vector<int64_t>& times() const { return t_us_; }

 private:
  std::optional<Rect> fixed_;
  std::vector<int64_t> t_us_;
  std::vector<Rect> rects_;
  int64_t track_id_ = -1;
};

}  // namespace saccade::ttc
