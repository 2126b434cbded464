// An HDF5 export in DSEC's layout (/events/{t,x,y,p}, /ms_to_idx, /t_offset,
// geometry attributes, /triggers, /imu), written in one pass over the events:
// they are appended in time order, and the rest is written when they are all
// there. The event columns are chunked datasets that grow as events come.
// Without compression their chunks are allocated as they grow, on 4 KiB
// boundaries, and their bytes are written there past libhdf5 and past the page
// cache (O_DIRECT, on a thread of their own), as the other exports write; with
// compression they go through libhdf5 chunk by chunk.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/event.h"
#include "engine/core/status.h"
#include "engine/io/recording.h"

namespace saccade::io {

// What the file holds besides the events, known once they have all gone by.
struct Hdf5Extras {
  int width = 0, height = 0;
  std::vector<Trigger> triggers;
  std::vector<ImuSample> imu;
};

class Hdf5EventWriter {
 public:
  // `file` is written (a temporary, renamed by the caller); messages name `path`.
  // `expected_events`, when known, keeps the chunks of a small file small.
  Hdf5EventWriter(std::string file, std::string path, std::string compression, uint64_t expected_events = 0);
  ~Hdf5EventWriter();
  Hdf5EventWriter(const Hdf5EventWriter&) = delete;
  Hdf5EventWriter& operator=(const Hdf5EventWriter&) = delete;

  // Creates the file and its (empty) event columns.
  Status create();
  // The next events, in time order.
  Status append(const Event* e, size_t n);
  // Writes what is left, the index and `extras`, and closes the file.
  Status finish(const Hdf5Extras& extras);

  uint64_t events() const;
  // Whether the columns went past the page cache (for tests: false where the
  // file system refuses O_DIRECT, or with compression).
  bool wrote_direct() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace saccade::io
