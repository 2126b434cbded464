// The body of an HDF5 export in DSEC's layout (/events/{t,x,y,p}, /ms_to_idx,
// /t_offset, geometry attributes, /triggers, /imu), written in two steps: first
// everything whose size is known from the plan, then the event columns, appended
// in time order. Without compression the columns are contiguous datasets at
// 4 KiB-aligned places in the file, and their bytes go there past libhdf5 and
// past the page cache (O_DIRECT, on a thread of their own), the way the other
// exports write; with compression they go through libhdf5 chunk by chunk.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/event.h"
#include "engine/core/status.h"
#include "engine/io/recording.h"

namespace saccade::io {

// What an export holds besides the event columns' contents.
struct Hdf5Plan {
  int width = 0, height = 0;
  uint64_t events = 0;
  // As DSEC's files: /events/t is relative to /t_offset, here the first event's
  // whole millisecond, so that a recording on an absolute clock (a Unix-time
  // AEDAT4, say) does not need a ms_to_idx from 1970 on. ms_to_idx[ms] is the
  // first event with t - t_offset >= ms * 1000 (empty for negative times).
  int64_t t_offset = 0;
  std::vector<uint64_t> ms_to_idx;
  std::vector<Trigger> triggers;
  std::vector<ImuSample> imu;

  // Takes the next time-sorted events into the count, t_offset and ms_to_idx.
  void add_events(const Event* e, size_t n);

 private:
  bool indexed_ = false;
  int64_t next_ms_ = 0;
};

class Hdf5EventWriter {
 public:
  // `file` is written (a temporary, renamed by the caller); messages name `path`.
  Hdf5EventWriter(std::string file, std::string path, std::string compression);
  ~Hdf5EventWriter();
  Hdf5EventWriter(const Hdf5EventWriter&) = delete;
  Hdf5EventWriter& operator=(const Hdf5EventWriter&) = delete;

  // Creates the file with everything in `plan` and room for plan.events events.
  Status create(const Hdf5Plan& plan);
  // The next events, in time order (plan.events of them in all).
  Status append(const Event* e, size_t n);
  // Writes what is left and closes the file; fails if fewer events came than planned.
  Status finish();

  // Whether the columns went past the page cache (for tests: false where the
  // file system refuses O_DIRECT, or with compression).
  bool wrote_direct() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace saccade::io
