#include "engine/detect/obstacle_sensors.h"

#include "engine/io/frames.h"

namespace saccade::detect {

ObstacleInputs ObstacleSensors::Inputs(const EventSpan& events) {
  ObstacleInputs in;
  in.events = events;
  in.camera = camera;
  in.imu = imu.empty() ? nullptr : &imu;
  in.odometry = odometry.empty() ? nullptr : &odometry;
  in.depth = depth.get();
  return in;
}

Result<ObstacleSensors> LoadObstacleSensors(const io::Recording& rec, const SessionFile* session, const Rig* rig,
                                            bool use_depth) {
  ObstacleSensors s;
  s.camera = CameraModel::Ideal(rec.info.width, rec.info.height, rec.info.width / 2.0);
  if (rig) {
    if (rig->event_camera.width() != rec.info.width || rig->event_camera.height() != rec.info.height)
      return Status::BadInput("the rig's event camera is " + std::to_string(rig->event_camera.width()) + "x" +
                              std::to_string(rig->event_camera.height()) + " but the events are " +
                              std::to_string(rec.info.width) + "x" + std::to_string(rec.info.height));
    s.camera = rig->event_camera;
    s.camera_from_rig = true;
  }
  s.imu = rec.imu;
  if (!session) return s;
  if (const std::string p = session->source("imu"); !p.empty() && s.imu.empty()) {
    auto r = io::ReadImuCsv(p);
    if (!r.ok()) return r.status();
    s.imu = std::move(r).value();
  }
  if (const std::string p = session->source("odometry"); !p.empty()) {
    auto r = io::ReadOdometryCsv(p);
    if (!r.ok()) return r.status();
    s.odometry = std::move(r).value();
  }
  if (const std::string p = session->source("depth"); !p.empty() && use_depth && rig) {
    auto frames = io::OpenFrames(p);
    if (!frames.ok()) return frames.status();
    s.depth = std::make_unique<EventFrameDepth>(std::move(frames).value(), *rig);
  }
  return s;
}

}  // namespace saccade::detect
