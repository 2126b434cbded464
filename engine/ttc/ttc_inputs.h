// What a TTC run needs, taken from a loaded Sequence: its events, the event
// camera of its rig (else pixels about the image centre), the target's box track
// (a fixed rectangle, or a track of the ground-truth boxes) and, for rgb-foe, its
// frames opened anew (so a worker thread does not share the viewer's decoder).
#pragma once

#include <memory>
#include <optional>

#include "engine/session/sequence.h"
#include "engine/ttc/ttc_runner.h"

namespace saccade::ttc {

struct TargetChoice {
  std::optional<Rect> fixed_box;  // event-camera pixels
  int64_t track_id = -1;          // in the ground-truth boxes; -1: the longest track
};

// The event camera's undistortion: the rig's camera when it matches the
// recording's size, else an ideal camera with its principal point at the centre.
motion::Undistorter EventUndistorter(const Sequence& seq);

// `frames` receives the frame source when with_frames (and the sequence has frames
// and RGB boxes); it must outlive the runner.
Result<TtcInputs> TtcInputsFromSequence(const Sequence& seq, const TargetChoice& target, bool with_frames,
                                        std::unique_ptr<io::FrameSource>* frames);

}  // namespace saccade::ttc
