// RAW output straight from the decoder (`convert IN OUT.raw --no-cache`): the
// decoder's batches are encoded as they come, so the recording is never held in
// memory, and the file holds the same bytes as WriteEvt2 / WriteEvt3 of the
// whole recording.
//
// Two things tie a RAW file's words to more than one batch:
// - EVT 3.0 puts a run of events at one time, row and polarity into a vector,
//   so the events at a batch's last microsecond wait for the next batch;
// - a trigger goes before the events at its time, so a trigger must be known
//   before those events are encoded, and the writers put the triggers in time
//   order. Most decoders give the triggers after all the events (RAW's, sorted,
//   at the end). When a trigger comes after events it should precede, or out of
//   time order, the file is written again in a second decoding pass, with every
//   trigger known from the first.
// The header (geometry, identifying keys) is written first; when the decoding
// changes it (a geometry inferred from the data), the second pass uses the
// final one.
#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "engine/io/decode_sink.h"
#include "engine/io/reader.h"
#include "engine/io/stats_sink.h"
#include "engine/io/writers.h"

namespace saccade::io {

namespace {

class RawStreamSink final : public DecodeSink {
 public:
  // `known`: every trigger of the cut, in time order, known in advance (the
  // second pass); the decoder's own are then ignored.
  RawStreamSink(AtomicFile* file, const std::string& encoding, int64_t t0_us, int64_t t1_us,
                const std::vector<Trigger>* known)
      : file_(file), encoder_(encoding), encoding_(encoding), cut_(t0_us, t1_us) {
    if (known) {
      pending_ = *known;
      known_ = true;
    }
  }

  Status on_events(const Event* e, size_t n) override {
    const Event *b = nullptr, *end = nullptr;
    SACCADE_RETURN_IF_ERROR(cut_.take(e, n, &b, &end));
    if (b == end) return Status::Ok();
    if (written_ == 0 && held_.empty()) SACCADE_RETURN_IF_ERROR(RawCanHold(encoding_, 0, 0, b));
    held_.insert(held_.end(), b, end);
    // The events at the last microsecond wait: the next batch may continue them.
    const int64_t last = held_.back().t_us;
    const auto split = std::lower_bound(held_.begin(), held_.end(), last,
                                        [](const Event& a, int64_t t) { return a.t_us < t; });
    const size_t k = static_cast<size_t>(split - held_.begin());
    if (k == 0) return Status::Ok();
    SACCADE_RETURN_IF_ERROR(encode(held_.data(), k, last));
    held_.erase(held_.begin(), split);
    return Status::Ok();
  }

  Status on_triggers(const Trigger* t, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      if (!cut_.contains(t[i].t_us)) continue;
      seen_.push_back(t[i]);
      if (known_) continue;
      // Too late for this pass when an event it precedes is already encoded, or
      // when it comes before a trigger already taken.
      if (late_ || (encoded_any_ && t[i].t_us <= last_encoded_t_) ||
          (!pending_.empty() && t[i].t_us < pending_.back().t_us))
        late_ = true;
      else
        pending_.push_back(t[i]);
    }
    return Status::Ok();
  }

  // The held events and every trigger left.
  Status finish() { return encode(held_.data(), held_.size(), std::numeric_limits<int64_t>::max()); }

  uint64_t events() const { return written_; }
  // Whether this pass placed every trigger where the whole-recording writer would.
  bool complete() const { return !late_; }
  // The decoder's triggers in the cut, in time order (the order the writers put them in).
  std::vector<Trigger> triggers() const {
    std::vector<Trigger> t = seen_;
    std::stable_sort(t.begin(), t.end(), [](const Trigger& a, const Trigger& b) { return a.t_us < b.t_us; });
    return t;
  }

 private:
  // Events [e, e + n) (all before `before_us`) with the triggers before `before_us`.
  Status encode(const Event* e, size_t n, int64_t before_us) {
    WriteInput slice;
    slice.events = EventSpan(e, n);
    size_t k = next_trigger_;
    while (k < pending_.size() && pending_[k].t_us < before_us) ++k;
    slice.triggers.assign(pending_.begin() + static_cast<std::ptrdiff_t>(next_trigger_),
                          pending_.begin() + static_cast<std::ptrdiff_t>(k));
    next_trigger_ = k;
    if (slice.events.empty() && slice.triggers.empty()) return Status::Ok();
    words_.clear();
    SACCADE_RETURN_IF_ERROR(encoder_.encode(slice, &words_));
    SACCADE_RETURN_IF_ERROR(file_->write(words_));
    if (n > 0) {
      encoded_any_ = true;
      last_encoded_t_ = e[n - 1].t_us;
    }
    written_ += n;
    return Status::Ok();
  }

  AtomicFile* file_;
  RawWordEncoder encoder_;
  std::string encoding_;
  TimeCut cut_;
  std::vector<Event> held_;
  std::vector<Trigger> pending_;  // in time order; [next_trigger_, end) not yet encoded
  size_t next_trigger_ = 0;
  bool known_ = false;
  std::vector<Trigger> seen_;  // the decoder's triggers in the cut, as they came
  bool late_ = false;
  bool encoded_any_ = false;
  int64_t last_encoded_t_ = std::numeric_limits<int64_t>::min();
  uint64_t written_ = 0;
  std::string words_;
};

struct PassResult {
  uint64_t events = 0;
  bool complete = false;
  std::vector<Trigger> triggers;
  std::string header;  // the header the decoded recording calls for
};

// The RAW header a recording with `info` calls for.
std::string HeaderOf(const SourceInfo& info, const std::string& encoding) {
  WriteInput in;
  in.width = info.width;
  in.height = info.height;
  in.metadata = info.metadata;
  return RawStreamHeader(in, encoding);
}

// One decoding pass into `out`. The second pass has `known` triggers and the
// `header` the first found.
Result<PassResult> StreamPass(const std::string& in_path, const ReadOptions& read, const std::string& out,
                              int64_t t0_us, int64_t t1_us, const WriteOptions& options, const Progress& progress,
                              const std::vector<Trigger>* known, const std::string* header) {
  auto reader = CreateReader(in_path, read);
  if (!reader.ok()) return reader.status();
  const SourceInfo& start = (*reader)->info();
  SACCADE_RETURN_IF_ERROR(RawCanHold(options.encoding, start.width, start.height, nullptr));
  const std::string written_header = header ? *header : HeaderOf(start, options.encoding);
  AtomicFile f(out, FileOptionsFor(options));
  SACCADE_RETURN_IF_ERROR(f.open());
  SACCADE_RETURN_IF_ERROR(f.write(written_header));
  RawStreamSink sink(&f, options.encoding, t0_us, t1_us, known);
  StatsSink stats(&sink, start.width, start.height);
  SACCADE_RETURN_IF_ERROR((*reader)->decode(stats, progress).WithContext(in_path));
  SourceInfo info = (*reader)->info();
  SACCADE_RETURN_IF_ERROR(stats.finish(&info));  // the same checks as opening the file
  SACCADE_RETURN_IF_ERROR(RawCanHold(options.encoding, info.width, info.height, nullptr));
  PassResult r;
  r.header = HeaderOf(info, options.encoding);
  r.triggers = sink.triggers();
  const auto same = [](const std::vector<Trigger>& a, const std::vector<Trigger>& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const Trigger& x, const Trigger& y) {
      return x.t_us == y.t_us && x.id == y.id && x.value == y.value;
    });
  };
  r.complete = (known ? same(r.triggers, *known) : sink.complete()) && r.header == written_header;
  if (!r.complete) return r;  // the temporary file is dropped
  SACCADE_RETURN_IF_ERROR(sink.finish());
  SACCADE_RETURN_IF_ERROR(f.commit());
  r.events = sink.events();
  return r;
}

}  // namespace

Result<uint64_t> DecodeToRaw(const std::string& in_path, const ReadOptions& read, const std::string& out,
                             int64_t t0_us, int64_t t1_us, const WriteOptions& options, const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(read.Check());
  SACCADE_RETURN_IF_ERROR(options.Check());
  auto first = StreamPass(in_path, read, out, t0_us, t1_us, options, progress, nullptr, nullptr);
  if (!first.ok()) return first.status();
  if (first->complete) return first->events;
  // Its own stage, so that the progress shown starts again rather than waiting at 100 %.
  const Progress again([progress](double f, const std::string& stage) {
    return progress.report(f, stage + " again, placing the triggers");
  });
  auto second = StreamPass(in_path, read, out, t0_us, t1_us, options, again, &first->triggers, &first->header);
  if (!second.ok()) return second.status();
  if (!second->complete)  // the file changed between the passes
    return Status::IoError(in_path + ": changed while it was being converted "
                                     "(its triggers or header differ in a second reading)");
  return second->events;
}

}  // namespace saccade::io
