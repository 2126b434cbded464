#include "engine/io/writers.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>

#include "engine/core/atomic_file.h"
#include "engine/io/reader.h"

namespace saccade::io {

namespace {

bool Report(const Progress& p, size_t i, size_t n, const char* stage) {
  return p.report(n ? static_cast<double>(i) / n : 1.0, stage);
}

}  // namespace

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
  o.durable = options.sync;
  return o;
}

namespace {

// Decimal text of 0..9999, four characters each with the length beside: the
// coordinates of every sensor Saccade reads (up to 8192) take one copy each.
struct SmallNumbers {
  char text[10000][4];
  uint8_t len[10000];
  SmallNumbers() {
    for (int v = 0; v < 10000; ++v) {
      char buf[8];
      const auto r = std::to_chars(buf, buf + sizeof buf, v);
      len[v] = static_cast<uint8_t>(r.ptr - buf);
      std::memcpy(text[v], buf, 4);
    }
  }
};

inline char* PutCoordinate(char* p, char* end, uint16_t v, const SmallNumbers& t) {
  if (v < 10000) {
    std::memcpy(p, t.text[v], 4);
    return p + t.len[v];
  }
  return std::to_chars(p, end, v).ptr;
}

}  // namespace

Status WriteCsv(const std::string& path, const WriteInput& in, const WriteOptions& options, const Progress& progress) {
  static const SmallNumbers kSmall;
  AtomicFile f(path, FileOptionsFor(options));
  SACCADE_RETURN_IF_ERROR(f.open());
  SACCADE_RETURN_IF_ERROR(f.write(std::string("t,x,y,p\n")));
  // Lines are formatted straight into the file's buffer, a block at a time. Many
  // events share their microsecond: its text is formatted once and copied.
  constexpr size_t kBlock = 1 << 14;                  // events per block
  constexpr size_t kLineMax = 20 + 1 + 5 + 1 + 5 + 3;  // int64, two uint16, polarity, separators
  const EventSpan& ev = in.events;
  char t_text[24];
  size_t t_len = 0;
  int64_t t_prev = 0;
  bool have_t = false;
  for (size_t i0 = 0; i0 < ev.size(); i0 += kBlock) {
    const size_t i1 = std::min(ev.size(), i0 + kBlock);
    // 4 spare bytes: the coordinate copies write four characters whatever the length.
    auto room = f.space(kBlock * kLineMax + 4);
    if (!room.ok()) return room.status();
    char* const start = *room;
    char* p = start;
    char* const end = start + kBlock * kLineMax + 4;
    for (size_t i = i0; i < i1; ++i) {
      const Event& e = ev[i];
      if (!have_t || e.t_us != t_prev) {
        t_len = static_cast<size_t>(std::to_chars(t_text, t_text + 20, e.t_us).ptr - t_text);
        t_text[t_len] = ',';
        t_prev = e.t_us;
        have_t = true;
      }
      std::memcpy(p, t_text, 24);  // fixed size: one copy; only t_len + 1 bytes count
      p += t_len + 1;
      p = PutCoordinate(p, end, e.x, kSmall);
      *p++ = ',';
      p = PutCoordinate(p, end, e.y, kSmall);
      *p++ = ',';
      *p++ = e.polarity ? '1' : '0';
      *p++ = '\n';
    }
    SACCADE_RETURN_IF_ERROR(f.commit_space(static_cast<size_t>(p - start)));
    if ((i0 & 0xFFFFF) == 0 && !Report(progress, i0, ev.size(), "writing CSV")) return Status::Cancelled("writing cancelled");
  }
  return f.commit();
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
