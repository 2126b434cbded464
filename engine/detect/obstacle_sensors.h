// The sensors paper 002's detector uses beside the events, gathered from a
// recording and its session: the IMU (rotation compensation), the odometry
// (velocity), the depth camera's images re-projected into the event camera
// (translation compensation and obstacle depth), and the event camera model.
#pragma once

#include <memory>
#include <vector>

#include "engine/core/camera_model.h"
#include "engine/core/status.h"
#include "engine/detect/ego_motion.h"
#include "engine/detect/obstacle.h"
#include "engine/io/recording.h"
#include "engine/io/sensors.h"
#include "engine/core/rig.h"
#include "engine/session/session_file.h"

namespace saccade::detect {

struct ObstacleSensors {
  CameraModel camera;
  bool camera_from_rig = false;  // otherwise an ideal camera with a 90-degree field of view
  std::vector<io::ImuSample> imu;
  std::vector<io::OdometrySample> odometry;
  std::unique_ptr<EventFrameDepth> depth;  // null without a depth source (or when not wanted)

  // Inputs for RunObstacleDetector over `events` (pointing into this object).
  ObstacleInputs Inputs(const EventSpan& events);
};

// The recording's own IMU, or the session's "imu" CSV; its "odometry" CSV; its
// "depth" image folder (with the rig, and only when `use_depth`). Sources the
// session names but that fail to load are an error.
Result<ObstacleSensors> LoadObstacleSensors(const io::Recording& recording, const SessionFile* session, const Rig* rig,
                                            bool use_depth = true);

}  // namespace saccade::detect
