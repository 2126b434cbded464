// Between Saccade's time-keyed objects and the frame-numbered formats (COCO,
// CVAT video, YOLO, MOT, event boxes): sampling objects at a camera's frame
// times, and building tracks back from boxes found on frames.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/annot/annotation.h"

namespace saccade::annot {

// The camera's frame times, or (when it has none) every keyframe time of its objects.
std::vector<int64_t> FrameTimes(const Annotations& a, const std::string& camera);
// Index of the frame nearest to t (ties: the earlier); -1 when there are no frames.
int NearestFrame(const std::vector<int64_t>& frames, int64_t t_us);
// The state of `obj` at each frame (a shape only at the frame nearest to its time).
std::vector<std::optional<BoxState>> SampleAtFrames(const Object& obj, const std::vector<int64_t>& frames);
// The camera every object is on; with objects on several cameras, `wanted` must name one.
Result<std::string> ExportCamera(const Annotations& a, const std::string& wanted);
// The camera's image size for a format that stores it (`format` names it in the
// message), or InvalidArgument saying where a size can come from.
Status CheckImageSize(const Annotations& a, const std::string& camera, const char* format);

// One box read from a frame-numbered file.
struct FrameBox {
  int64_t track_id = -1;  // the track it belongs to (its object id); -1: a shape
  std::string label;
  size_t frame = 0;
  Rect box;
  bool occluded = false;
  bool outside = false;
  std::optional<bool> keyframe;  // known when the format says it
  AttributeValues attributes;
  std::string source;    // the object's source when the format says it
  int z_order = 0;
  int64_t id_hint = -1;  // a shape's id when the format keeps one
};

// Builds objects on `camera` from boxes: boxes without a track become shapes
// (numbered after the largest track id); a track's boxes become a track with an outside keyframe on the frame after each
// run of visible frames that does not reach the last frame. With keyframe flags
// only the flagged boxes are kept; without, every box is a keyframe and the
// ones interpolation reproduces are dropped. Labels and attributes not in
// `labels` are added to it (as text attributes, immutable when constant over
// an object) and reported in `notes`.
std::vector<Object> BuildObjects(const std::vector<FrameBox>& boxes, const std::vector<int64_t>& frames,
                                 const std::string& camera, std::vector<Label>* labels,
                                 std::vector<std::string>* notes);

}  // namespace saccade::annot
