#include "engine/ttc/ttc_inputs.h"

namespace saccade::ttc {

motion::Undistorter EventUndistorter(const Sequence& seq) {
  const io::SourceInfo& info = seq.events->info;
  if (seq.rig && seq.rig->event_camera.width() == info.width && seq.rig->event_camera.height() == info.height)
    return motion::Undistorter(seq.rig->event_camera);
  return motion::Undistorter(info.width, info.height, motion::PixelFrame::ImageCentre(info.width, info.height));
}

Result<TtcInputs> TtcInputsFromSequence(const Sequence& seq, const TargetChoice& target, bool with_frames,
                                        std::unique_ptr<io::FrameSource>* frames) {
  if (!seq.events) return Status::InvalidArgument("the sequence has no events");
  TtcInputs in;
  in.events = seq.events->events.span();
  in.undistorter = EventUndistorter(seq);
  if (target.fixed_box) {
    in.track = BoxTrack::Fixed(*target.fixed_box);
  } else {
    if (seq.gt_boxes.empty()) return Status::InvalidArgument("the sequence has no ground-truth boxes: give a fixed box");
    auto t = BoxTrack::FromBoxes(seq.gt_boxes, "event", target.track_id);
    if (!t.ok()) return t.status();
    in.track = std::move(t).value();
  }
  if (with_frames) {
    const std::string path = seq.session ? seq.session->source("frames") : std::string();
    if (path.empty()) return Status::InvalidArgument("rgb-foe needs RGB frames; the sequence has none");
    auto f = io::OpenFrames(path);
    if (!f.ok()) return f.status();
    *frames = std::move(f).value();
    in.frames = frames->get();
    in.frames_shift_us = FramesShiftUs(seq);
    auto t = BoxTrack::FromBoxes(seq.gt_boxes, "rgb", in.track.track_id());
    if (!t.ok()) return Status::InvalidArgument("rgb-foe needs boxes in the RGB camera: " + t.status().message());
    in.rgb_track = std::move(t).value();
  }
  return in;
}

}  // namespace saccade::ttc
