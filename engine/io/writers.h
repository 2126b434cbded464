// Writers of event recordings: CSV (t,x,y,p in integer microseconds), Saccade
// HDF5 (the DSEC-compatible /events/{t,x,y,p} layout plus geometry attributes,
// triggers and IMU), and Prophesee RAW EVT 2.0 (for Prophesee tools). Every
// writer writes to a temporary file and renames it into place, so a failed
// write never leaves a half file under the requested name.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "engine/core/event_span.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/io/recording.h"

namespace saccade::io {

// What to write: a slice of events and the side streams in the same time range.
struct WriteInput {
  EventSpan events;
  std::vector<Trigger> triggers;
  std::vector<ImuSample> imu;
  int width = 0, height = 0;
  std::map<std::string, std::string> metadata;  // carried into headers where the format allows
};

Status WriteCsv(const std::string& path, const WriteInput& in, const Progress& progress = Progress());
Status WriteHdf5(const std::string& path, const WriteInput& in, const Progress& progress = Progress());
Status WriteEvt2(const std::string& path, const WriteInput& in, const Progress& progress = Progress());

// Picks the writer by the extension of `path`: .csv/.txt, .h5/.hdf5, .raw.
Status WriteByExtension(const std::string& path, const WriteInput& in, const Progress& progress = Progress());

// The slice [t0_us, t1_us) of a recording, with its triggers and IMU samples.
WriteInput SliceForWriting(const Recording& rec, int64_t t0_us, int64_t t1_us);

}  // namespace saccade::io
