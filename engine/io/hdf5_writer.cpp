// The Saccade HDF5 writer, from a recording or straight from a decoder (one
// pass); the file is Hdf5EventWriter's (DSEC's layout plus geometry attributes,
// /triggers and /imu). Events go out in slabs, column by column, so memory stays
// bounded.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "engine/io/decode_sink.h"
#include "engine/io/hdf5_event_writer.h"
#include "engine/io/reader.h"
#include "engine/io/stats_sink.h"
#include "engine/io/writers.h"

namespace saccade::io {

namespace {

// Removes the temporary unless the export was moved into place.
struct Temporary {
  std::string path;
  bool keep = false;
  ~Temporary() {
    if (!keep) ::unlink(path.c_str());
  }
};

// fsync if asked, then the rename into place.
Status Commit(Temporary* tmp, const std::string& path, const WriteOptions& options) {
  if (options.sync) {
    const int fd = ::open(tmp->path.c_str(), O_RDONLY | O_CLOEXEC);
    const bool synced = fd >= 0 && ::fsync(fd) == 0;
    const int err = errno;
    if (fd >= 0) ::close(fd);
    if (!synced) return Status::IoError("flushing " + tmp->path + ": " + std::strerror(err));
  }
  if (::rename(tmp->path.c_str(), path.c_str()) != 0)
    return Status::IoError("cannot move " + tmp->path + " to " + path + ": " + std::strerror(errno));
  tmp->keep = true;
  return Status::Ok();
}

std::string TemporaryFor(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

// A decoder's events of [t0, t1) into the file, with the triggers and IMU
// samples of the same cut.
class Hdf5Sink final : public DecodeSink {
 public:
  Hdf5Sink(Hdf5EventWriter* out, Hdf5Extras* extras, int64_t t0, int64_t t1) : out_(out), extras_(extras), cut_(t0, t1) {}
  Status on_events(const Event* e, size_t n) override {
    const Event *b = nullptr, *end = nullptr;
    SACCADE_RETURN_IF_ERROR(cut_.take(e, n, &b, &end));
    return out_->append(b, static_cast<size_t>(end - b));
  }
  Status on_triggers(const Trigger* t, size_t n) override {
    for (size_t i = 0; i < n; ++i)
      if (cut_.contains(t[i].t_us)) extras_->triggers.push_back(t[i]);
    return Status::Ok();
  }
  Status on_imu(const ImuSample* s, size_t n) override {
    for (size_t i = 0; i < n; ++i)
      if (cut_.contains(s[i].t_us)) extras_->imu.push_back(s[i]);
    return Status::Ok();
  }

 private:
  Hdf5EventWriter* out_;
  Hdf5Extras* extras_;
  TimeCut cut_;
};

}  // namespace

Status WriteHdf5(const std::string& path, const WriteInput& in, const WriteOptions& options, const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(options.Check());
  Temporary tmp{TemporaryFor(path)};
  const EventSpan& ev = in.events;
  {
    Hdf5EventWriter out(tmp.path, path, options.compression, ev.size());
    SACCADE_RETURN_IF_ERROR(out.create());
    constexpr size_t kStep = size_t{1} << 22;  // events between progress reports
    for (size_t i = 0; i < ev.size(); i += kStep) {
      SACCADE_RETURN_IF_ERROR(out.append(ev.data() + i, std::min(kStep, ev.size() - i)));
      if (!progress.report(static_cast<double>(i) / ev.size(), "writing HDF5")) return Status::Cancelled("writing cancelled");
    }
    Hdf5Extras extras;
    extras.width = in.width;
    extras.height = in.height;
    extras.triggers = in.triggers;
    extras.imu = in.imu;
    SACCADE_RETURN_IF_ERROR(out.finish(extras));
  }
  return Commit(&tmp, path, options);
}

Result<uint64_t> DecodeToHdf5(const std::string& in_path, const ReadOptions& read, const std::string& out,
                              int64_t t0_us, int64_t t1_us, const WriteOptions& options, const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(read.Check());
  SACCADE_RETURN_IF_ERROR(options.Check());
  auto reader = CreateReader(in_path, read);
  if (!reader.ok()) return reader.status();
  Temporary tmp{TemporaryFor(out)};
  uint64_t written = 0;
  {
    Hdf5EventWriter writer(tmp.path, out, options.compression);
    SACCADE_RETURN_IF_ERROR(writer.create());
    Hdf5Extras extras;
    Hdf5Sink sink(&writer, &extras, t0_us, t1_us);
    // The same checks as opening the file; the geometry is known at the end.
    StatsSink stats(&sink, (*reader)->info().width, (*reader)->info().height);
    SACCADE_RETURN_IF_ERROR((*reader)->decode(stats, progress).WithContext(in_path));
    SourceInfo info = (*reader)->info();
    SACCADE_RETURN_IF_ERROR(stats.finish(&info));
    extras.width = info.width;
    extras.height = info.height;
    SACCADE_RETURN_IF_ERROR(writer.finish(extras));
    written = writer.events();
  }
  SACCADE_RETURN_IF_ERROR(Commit(&tmp, out, options));
  return written;
}

}  // namespace saccade::io
