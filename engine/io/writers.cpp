#include "engine/io/writers.h"

#include <algorithm>

#include "engine/core/atomic_file.h"
#include "engine/io/reader.h"

namespace saccade::io {

WriteInput SliceForWriting(const Recording& rec, int64_t t0, int64_t t1) {
  WriteInput in;
  in.events = rec.events.slice(t0, t1);
  for (const auto& t : rec.triggers)
    if (t.t_us >= t0 && t.t_us < t1) in.triggers.push_back(t);
  for (const auto& s : rec.imu)
    if (s.t_us >= t0 && s.t_us < t1) in.imu.push_back(s);
  in.width = rec.info.width;
  in.height = rec.info.height;
  in.metadata = rec.info.metadata;
  return in;
}

Status WriteOptions::Check() const {
  if (encoding != "evt2" && encoding != "evt3")
    return Status::InvalidArgument("--encoding must be evt2 or evt3, not '" + encoding + "'");
  if (compression != "none" && compression != "gzip" && compression != "lz4" && compression != "zstd")
    return Status::InvalidArgument("--compression must be none, gzip, lz4 or zstd, not '" + compression + "'");
  return Status::Ok();
}

AtomicFile::Options FileOptionsFor(const WriteOptions& options) {
  AtomicFile::Options o;
  o.background = true;
  o.direct = true;
  o.durable = options.sync;
  return o;
}

Status WriteByExtension(const std::string& path, const WriteInput& in, const WriteOptions& options,
                        const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(options.Check());
  const std::string ext = LowerExtension(path);
  if (ext == ".csv" || ext == ".txt") return WriteCsv(path, in, options, progress);
  if (ext == ".h5" || ext == ".hdf5") return WriteHdf5(path, in, options, progress);
  if (ext == ".raw")
    return options.encoding == "evt3" ? WriteEvt3(path, in, options, progress) : WriteEvt2(path, in, options, progress);
  return Status::InvalidArgument("cannot choose a writer for '" + path + "': use .csv, .txt, .h5, .hdf5 or .raw");
}

}  // namespace saccade::io
