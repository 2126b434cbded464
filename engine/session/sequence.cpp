#include "engine/session/sequence.h"

#include "engine/io/ttc_series.h"
#include "engine/session/open_input.h"

namespace saccade {

int64_t FramesShiftUs(int64_t frames_offset_us, const Rig* rig) {
  return frames_offset_us + (rig ? rig->rgb_time_offset_us : 0);
}

int64_t FramesShiftUs(const SessionFile* session, const Rig* rig) {
  return FramesShiftUs(session ? session->offset_us("frames") : 0, rig);
}

int64_t FramesShiftUs(const Sequence& seq) {
  return FramesShiftUs(seq.session ? &*seq.session : nullptr, seq.rig ? &*seq.rig : nullptr);
}

Status CheckStreamFile(const std::string& role, const std::string& path) {
  if (role == "frames" || role == "depth") return io::OpenFrames(path).status();
  if (role == "imu") return io::ReadImuCsv(path).status();
  if (role == "odometry") return io::ReadOdometryCsv(path).status();
  return Status::InvalidArgument("'" + role + "' is not a stream that can be added");
}

Result<std::unique_ptr<Sequence>> LoadSequence(const std::string& path, const io::OpenOptions& options,
                                               const Progress& progress) {
  auto seq = std::make_unique<Sequence>();
  seq->path = path;
  std::string events = path;
  if (IsSessionFile(path)) {
    auto s = ReadSessionFile(path, options.allow_outside_paths);
    if (!s.ok()) return s.status();
    seq->session = *s;
    auto e = s->events_source();  // opened directly: the session is read once
    if (!e.ok()) return e.status();
    events = *e;
  }
  io::OpenOptions open = options;
  if (seq->session) {
    auto o = WithSessionReadOptions(*seq->session, "events", options);
    if (!o.ok()) return o.status();
    open = *o;
  }
  seq->events_read_options = ChangedReadOptions(open.read);
  auto rec = io::OpenRecording(events, open, progress.sub(0, 0.9));
  if (!rec.ok()) return rec.status();
  seq->events = std::move(rec).value();
  seq->imu = seq->events->imu;
  if (seq->session) {
    const SessionFile& s = *seq->session;
    // Each stream the session names is read here; one that fails is the load's error.
    const auto load = [&s](const char* role, auto read, auto* into) -> Status {
      const std::string f = s.source(role);
      if (f.empty()) return Status::Ok();
      auto r = read(f);
      if (!r.ok()) return r.status();
      *into = std::move(r).value();
      return Status::Ok();
    };
    const auto frames = [](const std::string& f) { return io::OpenFrames(f); };
    SACCADE_RETURN_IF_ERROR(load("frames", frames, &seq->frames));
    SACCADE_RETURN_IF_ERROR(load("imu", io::ReadImuCsv, &seq->imu));
    SACCADE_RETURN_IF_ERROR(load("odometry", io::ReadOdometryCsv, &seq->odometry));
    SACCADE_RETURN_IF_ERROR(load("depth", frames, &seq->depth));
    if (auto it = s.gt.find("boxes"); it != s.gt.end()) {
      auto boxes = io::ReadBoxes(s.resolve(it->second));
      if (!boxes.ok()) return boxes.status();
      seq->gt_boxes = std::move(boxes).value();
    }
    if (auto it = s.gt.find("ttc"); it != s.gt.end()) {
      auto ttc = io::ReadTtcCsv(s.resolve(it->second));
      if (!ttc.ok()) return ttc.status();
      seq->gt_ttc_t_us = std::move(ttc->t_us);
      seq->gt_ttc_s = std::move(ttc->ttc_s);
    }
    if (!s.rig.empty()) {
      auto rig = ReadRigJson(s.resolve(s.rig));
      if (!rig.ok()) return rig.status();
      seq->rig = *rig;
    }
  }
  progress.report(1.0, "loaded");
  return seq;
}

}  // namespace saccade
