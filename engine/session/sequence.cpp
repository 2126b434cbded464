#include "engine/session/sequence.h"

#include "engine/io/ttc_series.h"

namespace saccade {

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
  auto rec = io::OpenRecording(events, options, progress.sub(0, 0.9));
  if (!rec.ok()) return rec.status();
  seq->events = std::move(rec).value();
  seq->imu = seq->events->imu;
  if (seq->session) {
    const SessionFile& s = *seq->session;
    if (const std::string f = s.source("frames"); !f.empty()) {
      auto frames = io::OpenFrames(f);
      if (!frames.ok()) return frames.status();
      seq->frames = std::move(frames).value();
    }
    if (const std::string f = s.source("imu"); !f.empty()) {
      auto imu = io::ReadImuCsv(f);
      if (!imu.ok()) return imu.status();
      seq->imu = std::move(imu).value();
    }
    if (const std::string f = s.source("odometry"); !f.empty()) {
      auto odo = io::ReadOdometryCsv(f);
      if (!odo.ok()) return odo.status();
      seq->odometry = std::move(odo).value();
    }
    if (const std::string f = s.source("depth"); !f.empty()) {
      auto depth = io::OpenFrames(f);
      if (!depth.ok()) return depth.status();
      seq->depth = std::move(depth).value();
    }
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
