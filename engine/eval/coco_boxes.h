// COCO inputs from timestamp-keyed boxes, as the Prophesee automotive toolbox
// evaluates event-camera detectors (src/metrics/coco_eval.py): each distinct GT
// timestamp is one image, and a detection counts for every GT timestamp within
// the time tolerance of its own (inclusive), so it may count more than once.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/eval/coco.h"
#include "engine/io/boxes.h"

namespace saccade::eval {

struct TimedCocoOptions {
  int64_t time_tol_us = 50000;
  std::string camera;  // only boxes of this camera ("" = every box)
};

// Categories are the GT's labels in sorted order, ids from 1; detections of
// other labels are dropped, as pycocotools drops unknown categories. GT ids
// start at 1 and GT areas are w * h.
CocoData CocoFromTimedBoxes(const std::vector<io::Box>& gt, const std::vector<io::Box>& dt,
                            const TimedCocoOptions& opt = {});

// Detections made at known frame times (the ends of event windows, RGB frame
// times): each frame is one image whose GT are the boxes of the GT time nearest
// to it within gt_tol_us, and whose detections are those stamped with exactly
// that time. `class_agnostic` puts every box in one category "object".
// GT boxes seen less than `min_visibility` (io::Box::visibility, the simulator's
// share of the object the camera sees) become crowd regions: finding them is not
// required, and detections on them are not false positives (MOTChallenge and
// KITTI leave heavily occluded objects out the same way).
struct FrameCocoOptions {
  int64_t gt_tol_us = 1000;
  std::string camera;
  bool class_agnostic = false;
  double min_visibility = 0.0;
};
CocoData CocoFromFrames(const std::vector<int64_t>& frame_t_us, const std::vector<io::Box>& gt,
                        const std::vector<io::Box>& dt, const FrameCocoOptions& opt = {});

// The GT without the tracks whose box centre moves slower than min_speed_px_s
// on average over the track's life (static objects give no events to a static camera).
std::vector<io::Box> MovingBoxes(const std::vector<io::Box>& gt, double min_speed_px_s);
// The same tracks kept with visibility 0, so that with a min_visibility they are
// crowd regions: for detectors on RGB frames, which do see parked cars, finding
// them is neither required nor a false positive.
std::vector<io::Box> StaticBoxesAsCrowd(const std::vector<io::Box>& gt, double min_speed_px_s);

}  // namespace saccade::eval
