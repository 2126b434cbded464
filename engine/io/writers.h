// Writers of event recordings: CSV (t,x,y,p in integer microseconds), Saccade
// HDF5 (the DSEC-compatible /events/{t,x,y,p} layout plus geometry attributes,
// triggers and IMU), and Prophesee RAW EVT 2.0 and 3.0 (for Prophesee tools).
// Every writer writes to a temporary file and renames it into place, so a
// failed write never leaves a half file under the requested name. The bytes go
// to the kernel on a thread of their own while the next buffer is formatted;
// like cp, the writers leave the write-back to disk to the system unless asked
// to wait for it (WriteOptions::sync).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/atomic_file.h"
#include "engine/core/event_span.h"
#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/io/read_options.h"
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

struct WriteOptions {
  // RAW files: "evt2" (EVT 2.0, the default) or "evt3" (EVT 3.0).
  std::string encoding = "evt2";
  // HDF5 datasets: "none" (no filter, the fastest, readable everywhere), "gzip"
  // (deflate level 1 with shuffle, built into every HDF5), "lz4" (filter 32004)
  // or "zstd" (Blosc with zstd and byte shuffle, filter 32001, as DSEC's files);
  // the last two through the system's HDF5 filter plugins.
  std::string compression = "none";
  // Wait until the file is on disk (fsync) before renaming it into place.
  bool sync = false;

  // InvalidArgument naming the bad value.
  Status Check() const;
};

Status WriteCsv(const std::string& path, const WriteInput& in, const WriteOptions& options = {},
                const Progress& progress = Progress());
Status WriteHdf5(const std::string& path, const WriteInput& in, const WriteOptions& options = {},
                 const Progress& progress = Progress());
Status WriteEvt2(const std::string& path, const WriteInput& in, const WriteOptions& options = {},
                 const Progress& progress = Progress());
Status WriteEvt3(const std::string& path, const WriteInput& in, const WriteOptions& options = {},
                 const Progress& progress = Progress());

// RAW bytes for a stream: the text header a RAW file starts with, and an
// encoder of consecutive slices of events and triggers ("evt2" or "evt3") whose
// words, appended in order, are the words a RAW file of all of them holds.
std::string RawStreamHeader(const WriteInput& in, const std::string& encoding);
// InvalidArgument when a RAW file of `encoding` cannot hold a sensor of this size
// or a recording whose first event is `first` (null: none); what every RAW writer checks.
Status RawCanHold(const std::string& encoding, int width, int height, const Event* first);
class RawWordEncoder {
 public:
  explicit RawWordEncoder(std::string encoding);
  ~RawWordEncoder();
  // Appends the words of the next slice (later than the previous ones) to *out.
  Status encode(const WriteInput& slice, std::string* out);

 private:
  struct State;
  std::string encoding_;
  std::unique_ptr<State> state_;
};

// Decodes `in_path` straight into the CSV file `out` (events in [t0_us, t1_us)),
// without holding the recording in memory: what `convert IN OUT.csv --no-cache`
// does. The same checks as opening the file apply. Returns the events written.
Result<uint64_t> DecodeToCsv(const std::string& in_path, const ReadOptions& read, const std::string& out,
                             int64_t t0_us, int64_t t1_us, const WriteOptions& options = {},
                             const Progress& progress = Progress());

// The same for an HDF5 file (`convert IN OUT.h5 --no-cache`).
Result<uint64_t> DecodeToHdf5(const std::string& in_path, const ReadOptions& read, const std::string& out,
                              int64_t t0_us, int64_t t1_us, const WriteOptions& options = {},
                              const Progress& progress = Progress());

// The same for a RAW file, EVT 2.0 or 3.0 by `options.encoding`
// (`convert IN OUT.raw --no-cache`): the bytes WriteEvt2 / WriteEvt3 write for
// the whole recording. Triggers that the decoder gives after events they must
// precede, or out of time order, cost a second decoding pass.
Result<uint64_t> DecodeToRaw(const std::string& in_path, const ReadOptions& read, const std::string& out,
                             int64_t t0_us, int64_t t1_us, const WriteOptions& options = {},
                             const Progress& progress = Progress());

// Picks the writer by the extension of `path`: .csv/.txt, .h5/.hdf5, .raw (the
// encoding from the options).
Status WriteByExtension(const std::string& path, const WriteInput& in, const WriteOptions& options = {},
                        const Progress& progress = Progress());

// The file writer the options ask for (background writing, fsync if `sync`).
AtomicFile::Options FileOptionsFor(const WriteOptions& options);

// The slice [t0_us, t1_us) of a recording, with its triggers and IMU samples.
WriteInput SliceForWriting(const Recording& rec, int64_t t0_us, int64_t t1_us);

}  // namespace saccade::io
