// A Sequence: what the workstation shows on one timeline. Loaded from a session
// file (events, frames, ground-truth boxes, rig) or from a single recording.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/progress.h"
#include "engine/core/rig.h"
#include "engine/io/boxes.h"
#include "engine/io/frames.h"
#include "engine/io/open.h"
#include "engine/io/sensors.h"
#include "engine/session/session_file.h"

namespace saccade {

struct Sequence {
  std::string path;  // what was opened
  std::optional<SessionFile> session;
  std::unique_ptr<io::Recording> events;
  std::unique_ptr<io::FrameSource> frames;  // null without frames
  // The sensors beside the events: the recording's own IMU or the session's
  // "imu" log, the "odometry" log, and the "depth" image stream (16-bit, mm).
  std::vector<io::ImuSample> imu;
  std::vector<io::OdometrySample> odometry;
  std::unique_ptr<io::FrameSource> depth;  // null without depth
  std::vector<io::Box> gt_boxes;
  // Ground-truth time to collision (gt/ttc.csv): time, TTC in s (inf when not closing).
  std::vector<int64_t> gt_ttc_t_us;
  std::vector<double> gt_ttc_s;
  std::optional<Rig> rig;
  // How the events were read: the read options that differ from the defaults
  // (a session keeps them as its read_options.events).
  nlohmann::json events_read_options;
};

// Reads a stream file of a session role once ("frames", "depth": a video or an
// image folder; "imu", "odometry": CSV logs), as LoadSequence would: the check
// before a session names it. InvalidArgument for another role.
Status CheckStreamFile(const std::string& role, const std::string& path);

// Opens a session file or a recording (decoding into the cache on first use).
// Frames, sensor logs, depth, boxes and rig of a session that fail to load are
// reported as an error: a session that names them must have them.
Result<std::unique_ptr<Sequence>> LoadSequence(const std::string& path, const io::OpenOptions& options,
                                               const Progress& progress = Progress());

// What puts the RGB frames' timestamps on the event clock: the session's "frames"
// offset plus the rig's rgb_time_offset_us (a frame stamped t is at t + shift).
// Either may be absent (null). The first form takes the frames offset as given
// (e.g. the views' current one, which the user may have changed since the save).
int64_t FramesShiftUs(int64_t frames_offset_us, const Rig* rig);
int64_t FramesShiftUs(const SessionFile* session, const Rig* rig);
int64_t FramesShiftUs(const Sequence& seq);

}  // namespace saccade
