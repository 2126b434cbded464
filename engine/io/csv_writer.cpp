// The CSV writer (t,x,y,p in integer microseconds), from a recording or straight
// from a decoder: both cores format groups of lines, the file's thread hands
// them to the kernel.
#include <algorithm>
#include <charconv>
#include <cstring>
#include <vector>

#include "engine/core/parallel.h"
#include "engine/io/reader.h"
#include "engine/io/stats_sink.h"
#include "engine/io/writers.h"

namespace saccade::io {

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

constexpr size_t kLineMax = 20 + 1 + 5 + 1 + 5 + 3;  // int64, two uint16, polarity, separators

// Formats n events as CSV lines into `out` (room for n * kLineMax + 4 bytes);
// returns the bytes written. A microsecond shared by several events (most are)
// is formatted once and copied.
size_t FormatLines(const Event* ev, size_t n, char* out) {
  static const SmallNumbers kSmall;
  char* p = out;
  char* const end = out + n * kLineMax + 4;  // 4 spare: coordinates copy four characters whatever their length
  char t_text[24];
  size_t t_len = 0;
  for (size_t i = 0; i < n; ++i) {
    const Event& e = ev[i];
    if (i == 0 || e.t_us != ev[i - 1].t_us) {
      t_len = static_cast<size_t>(std::to_chars(t_text, t_text + 20, e.t_us).ptr - t_text);
      t_text[t_len] = ',';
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
  return static_cast<size_t>(p - out);
}

// Writes the header, then events in rounds: every core formats a group of its
// own into its buffer, and the groups go to the file in order.
class CsvFormatter {
 public:
  explicit CsvFormatter(AtomicFile* f)
      : f_(f), threads_(ParallelThreads()), text_(threads_, std::vector<char>(kGroup * kLineMax + 4)), bytes_(threads_) {}

  Status start() { return f_->write(std::string("t,x,y,p\n")); }

  // Formats and writes e[0..n) now.
  Status write(const Event* e, size_t n) {
    for (size_t i0 = 0; i0 < n; i0 += kGroup * threads_) {
      ParallelFor(threads_, [&](size_t k0, size_t k1) {
        for (size_t k = k0; k < k1; ++k) {
          const size_t b = std::min(n, i0 + k * kGroup), end = std::min(n, b + kGroup);
          bytes_[k] = FormatLines(e + b, end - b, text_[k].data());
        }
      });
      for (size_t k = 0; k < threads_; ++k) SACCADE_RETURN_IF_ERROR(f_->write(text_[k].data(), bytes_[k]));
    }
    return Status::Ok();
  }

  // Collects events (a decoder's batches) until a whole round is there.
  Status add(const Event* e, size_t n) {
    pending_.insert(pending_.end(), e, e + n);
    if (pending_.size() < kGroup * threads_) return Status::Ok();
    const Status st = write(pending_.data(), pending_.size());
    pending_.clear();
    return st;
  }
  Status flush() {
    const Status st = write(pending_.data(), pending_.size());
    pending_.clear();
    return st;
  }

  static constexpr size_t kGroup = size_t{1} << 17;  // events per core and round

 private:
  AtomicFile* f_;
  size_t threads_;
  std::vector<std::vector<char>> text_;
  std::vector<size_t> bytes_;
  std::vector<Event> pending_;
};

// Decoded events in [t0, t1) into a CsvFormatter; the events must come in time order.
class CsvSink final : public DecodeSink {
 public:
  CsvSink(CsvFormatter* out, int64_t t0, int64_t t1) : out_(out), cut_(t0, t1) {}
  Status on_events(const Event* e, size_t n) override {
    const Event *b = nullptr, *end = nullptr;
    SACCADE_RETURN_IF_ERROR(cut_.take(e, n, &b, &end));
    written_ += static_cast<uint64_t>(end - b);
    return out_->add(b, static_cast<size_t>(end - b));
  }
  uint64_t written() const { return written_; }

 private:
  CsvFormatter* out_;
  TimeCut cut_;
  uint64_t written_ = 0;
};

}  // namespace

Status WriteCsv(const std::string& path, const WriteInput& in, const WriteOptions& options, const Progress& progress) {
  AtomicFile f(path, FileOptionsFor(options));
  SACCADE_RETURN_IF_ERROR(f.open());
  CsvFormatter csv(&f);
  SACCADE_RETURN_IF_ERROR(csv.start());
  const EventSpan& ev = in.events;
  constexpr size_t kStep = size_t{1} << 22;  // events between progress reports
  for (size_t i = 0; i < ev.size(); i += kStep) {
    SACCADE_RETURN_IF_ERROR(csv.write(ev.data() + i, std::min(kStep, ev.size() - i)));
    if (!progress.report(static_cast<double>(i) / ev.size(), "writing CSV")) return Status::Cancelled("writing cancelled");
  }
  return f.commit();
}

Result<uint64_t> DecodeToCsv(const std::string& in_path, const ReadOptions& read, const std::string& out,
                             int64_t t0_us, int64_t t1_us, const WriteOptions& options, const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(read.Check());
  auto reader = CreateReader(in_path, read);
  if (!reader.ok()) return reader.status();
  AtomicFile f(out, FileOptionsFor(options));
  SACCADE_RETURN_IF_ERROR(f.open());
  CsvFormatter csv(&f);
  SACCADE_RETURN_IF_ERROR(csv.start());
  CsvSink sink(&csv, t0_us, t1_us);
  StatsSink stats(&sink, (*reader)->info().width, (*reader)->info().height);
  SACCADE_RETURN_IF_ERROR((*reader)->decode(stats, progress).WithContext(in_path));
  SourceInfo info = (*reader)->info();
  SACCADE_RETURN_IF_ERROR(stats.finish(&info));  // the same checks as opening the file
  SACCADE_RETURN_IF_ERROR(csv.flush());
  SACCADE_RETURN_IF_ERROR(f.commit());
  return sink.written();
}

}  // namespace saccade::io
