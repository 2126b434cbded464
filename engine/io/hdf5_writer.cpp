// The Saccade HDF5 writer, from a recording or straight from a decoder; the file's
// body is Hdf5EventWriter's (DSEC's layout plus geometry attributes, /triggers and
// /imu). Events go out in slabs, column by column, so memory stays bounded.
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

// The first pass of a streamed export: what the file will hold besides the
// event columns (the events of [t0, t1), their count and index, side streams).
class PlanSink final : public DecodeSink {
 public:
  PlanSink(Hdf5Plan* plan, int64_t t0, int64_t t1) : plan_(plan), cut_(t0, t1) {}
  Status on_events(const Event* e, size_t n) override {
    const Event *b, *end;
    SACCADE_RETURN_IF_ERROR(cut_.take(e, n, &b, &end));
    plan_->add_events(b, static_cast<size_t>(end - b));
    return Status::Ok();
  }
  Status on_triggers(const Trigger* t, size_t n) override {
    for (size_t i = 0; i < n; ++i)
      if (cut_.contains(t[i].t_us)) plan_->triggers.push_back(t[i]);
    return Status::Ok();
  }
  Status on_imu(const ImuSample* s, size_t n) override {
    for (size_t i = 0; i < n; ++i)
      if (cut_.contains(s[i].t_us)) plan_->imu.push_back(s[i]);
    return Status::Ok();
  }

 private:
  Hdf5Plan* plan_;
  TimeCut cut_;
};

// The second pass: the same events, into the columns.
class ColumnSink final : public DecodeSink {
 public:
  ColumnSink(Hdf5EventWriter* out, int64_t t0, int64_t t1, uint64_t planned)
      : out_(out), cut_(t0, t1), planned_(planned) {}
  Status on_events(const Event* e, size_t n) override {
    const Event *b, *end;
    SACCADE_RETURN_IF_ERROR(cut_.take(e, n, &b, &end));
    const auto k = static_cast<size_t>(end - b);
    if (k > planned_ - count_) return Changed();
    count_ += k;
    return out_->append(b, k);
  }
  Status check() const { return count_ == planned_ ? Status::Ok() : Changed(); }

 private:
  Status Changed() const {
    return Status::BadInput("the file gave other events on its second reading than the " + std::to_string(planned_) +
                            " of its first (was it changed meanwhile?)");
  }
  Hdf5EventWriter* out_;
  TimeCut cut_;
  uint64_t planned_, count_ = 0;
};

}  // namespace

Status WriteHdf5(const std::string& path, const WriteInput& in, const WriteOptions& options, const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(options.Check());
  Temporary tmp{TemporaryFor(path)};
  const EventSpan& ev = in.events;
  Hdf5Plan plan;
  plan.width = in.width;
  plan.height = in.height;
  plan.add_events(ev.data(), ev.size());
  plan.triggers = in.triggers;
  plan.imu = in.imu;
  {
    Hdf5EventWriter out(tmp.path, path, options.compression);
    SACCADE_RETURN_IF_ERROR(out.create(plan));
    constexpr size_t kStep = size_t{1} << 22;  // events between progress reports
    for (size_t i = 0; i < ev.size(); i += kStep) {
      SACCADE_RETURN_IF_ERROR(out.append(ev.data() + i, std::min(kStep, ev.size() - i)));
      if (!progress.report(static_cast<double>(i) / ev.size(), "writing HDF5")) return Status::Cancelled("writing cancelled");
    }
    SACCADE_RETURN_IF_ERROR(out.finish());
  }
  return Commit(&tmp, path, options);
}

Result<uint64_t> DecodeToHdf5(const std::string& in_path, const ReadOptions& read, const std::string& out,
                              int64_t t0_us, int64_t t1_us, const WriteOptions& options, const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(read.Check());
  SACCADE_RETURN_IF_ERROR(options.Check());
  // Pass 1: the plan, with the same checks as opening the file.
  Hdf5Plan plan;
  {
    auto reader = CreateReader(in_path, read);
    if (!reader.ok()) return reader.status();
    PlanSink sink(&plan, t0_us, t1_us);
    StatsSink stats(&sink, (*reader)->info().width, (*reader)->info().height);
    SACCADE_RETURN_IF_ERROR((*reader)->decode(stats, progress.sub(0.0, 0.25)).WithContext(in_path));
    SourceInfo info = (*reader)->info();
    SACCADE_RETURN_IF_ERROR(stats.finish(&info));
    plan.width = info.width;
    plan.height = info.height;
  }
  // Pass 2: the events again, into the file.
  Temporary tmp{TemporaryFor(out)};
  {
    auto reader = CreateReader(in_path, read);
    if (!reader.ok()) return reader.status();
    Hdf5EventWriter writer(tmp.path, out, options.compression);
    SACCADE_RETURN_IF_ERROR(writer.create(plan));
    ColumnSink sink(&writer, t0_us, t1_us, plan.events);
    SACCADE_RETURN_IF_ERROR((*reader)->decode(sink, progress.sub(0.25, 1.0)).WithContext(in_path));
    SACCADE_RETURN_IF_ERROR(sink.check().WithContext(in_path));
    SACCADE_RETURN_IF_ERROR(writer.finish());
  }
  SACCADE_RETURN_IF_ERROR(Commit(&tmp, out, options));
  return plan.events;
}

}  // namespace saccade::io
