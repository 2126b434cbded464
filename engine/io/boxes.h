// Bounding boxes keyed by microsecond timestamps: the boxes CSV that the
// simulator and the detectors write, and the Gen1 / 1Mpx box .npy files.
#pragma once

#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::io {

struct Box {
  int64_t t_us = 0;
  int64_t track_id = -1;     // -1: not part of a track
  std::string label;         // class name, or the class id as text
  double x = 0, y = 0;       // top-left corner, pixels
  double w = 0, h = 0;       // size, pixels
  double score = 1.0;        // confidence in [0, 1]
  std::string camera;        // "event", "rgb" or "" (unspecified)
  double visibility = 1.0;   // share of the object the camera sees (ground truth; MOTChallenge's)
};

// CSV with header t_us,track_id,class,x,y,w,h,score[,camera][,visibility]; the
// visibility column is written only when some box is not fully visible.
Result<std::vector<Box>> ReadBoxesCsv(const std::string& path);
Status WriteBoxesCsv(const std::string& path, const std::vector<Box>& boxes);

// Gen1 / 1Mpx *_bbox.npy: fields t (or ts), x, y, w, h, class_id, track_id,
// class_confidence (or confidence), found by name.
Result<std::vector<Box>> ReadBoxesNpy(const std::string& path);
// Writes the canonical 40-byte BBOX_DTYPE record.
Status WriteBoxesNpy(const std::string& path, const std::vector<Box>& boxes);

// The boxes of `camera` ("" matches any) at the box time nearest to t_us, if that
// time is within `tolerance_us`; boxes without a camera match every camera.
std::vector<Box> BoxesNear(const std::vector<Box>& all, int64_t t_us, const std::string& camera,
                           int64_t tolerance_us = 20000);

// By extension: .csv or .npy.
Result<std::vector<Box>> ReadBoxes(const std::string& path);

}  // namespace saccade::io
