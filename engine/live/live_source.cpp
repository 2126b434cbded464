#include "engine/live/live_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "engine/core/log.h"
#include "engine/io/aedat4_format.h"
#include "engine/io/native_cache.h"
#include "engine/io/stats_sink.h"
#include "engine/io/writers.h"
#include "engine/live/net.h"
#include "engine/live/stream_decoder.h"

namespace saccade::live {

namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

constexpr size_t kReadBytes = 4 << 20;
constexpr size_t kMaxArrivals = 1 << 20;

}  // namespace

const char* LiveStateName(LiveState s) {
  switch (s) {
    case LiveState::kWaiting: return "waiting";
    case LiveState::kLive: return "live";
    case LiveState::kStalled: return "stalled";
    case LiveState::kReconnecting: return "reconnecting";
    case LiveState::kFinished: return "finished";
    case LiveState::kFailed: return "failed";
    case LiveState::kStopped: return "stopped";
  }
  return "?";
}

// Where decoded pieces go: the store (events older than those kept are left
// out and counted), the cache file being written, and the side streams.
class LiveSource::Sink final : public io::DecodeSink {
 public:
  Sink(LiveSource* src, io::DecodeSink* cache) : src_(src), cache_(cache) {}
  Status on_events(const Event* e, size_t n) override {
    if (n == 0) return Status::Ok();
    const Event* begin = e;
    const Event* end = e + n;
    if (last_t_ != INT64_MIN && begin->t_us < last_t_) {
      const Event* ok = std::find_if(begin, end, [&](const Event& x) { return x.t_us >= last_t_; });
      const uint64_t k = static_cast<uint64_t>(ok - begin);
      dropped_ += k;
      begin = ok;
      if (!warned_) {
        warned_ = true;
        src_->message(true, "the stream went back in time (to t=" + std::to_string(e->t_us) +
                                " us, before the last kept event at t=" + std::to_string(last_t_) +
                                " us): older events are left out");
      }
      if (begin == end) return Status::Ok();
    }
    // A full store stops the stream (FailedPrecondition-like: the message says why).
    SACCADE_RETURN_IF_ERROR(src_->store_->append(begin, static_cast<size_t>(end - begin)));
    for (const Event* p = begin; p < end; ++p) on_ += p->polarity > 0;
    if (count_ == 0) t_first_ = begin->t_us;
    count_ += static_cast<uint64_t>(end - begin);
    last_t_ = (end - 1)->t_us;
    if (cache_) SACCADE_RETURN_IF_ERROR(cache_->on_events(begin, static_cast<size_t>(end - begin)));
    return Status::Ok();
  }
  Status on_triggers(const io::Trigger* t, size_t n) override {
    {
      std::lock_guard<std::mutex> lock(src_->mu_);
      src_->new_triggers_.insert(src_->new_triggers_.end(), t, t + n);
      src_->triggers_.insert(src_->triggers_.end(), t, t + n);
    }
    return cache_ ? cache_->on_triggers(t, n) : Status::Ok();
  }
  Status on_imu(const io::ImuSample* s, size_t n) override {
    {
      std::lock_guard<std::mutex> lock(src_->mu_);
      src_->new_imu_.insert(src_->new_imu_.end(), s, s + n);
      src_->imu_.insert(src_->imu_.end(), s, s + n);
    }
    return cache_ ? cache_->on_imu(s, n) : Status::Ok();
  }

  uint64_t count_ = 0, on_ = 0, dropped_ = 0;
  int64_t t_first_ = 0, last_t_ = INT64_MIN;

 private:
  LiveSource* src_;
  io::DecodeSink* cache_;
  bool warned_ = false;
};

LiveSource::LiveSource(const LiveOptions& o) : opts_(o) {
  store_ = std::make_shared<LiveEventStore>(o.capacity_events);
  store_view_ = store_;
  status_.is_stream = IsStreamUrl(o.input);
  status_.info.path = o.input;
}

Result<std::unique_ptr<LiveSource>> LiveSource::Start(const LiveOptions& options) {
  SACCADE_RETURN_IF_ERROR(options.read.Check());
  const bool stream = IsStreamUrl(options.input);
  if (stream) {
    auto a = ParseTcpUrl(options.input);
    if (!a.ok()) return a.status();
  } else {
    struct stat st {};
    if (::stat(options.input.c_str(), &st) != 0)
      return Status::NotFound(options.input + ": " + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) return Status::InvalidArgument(options.input + ": not a regular file");
  }
  std::unique_ptr<LiveSource> s;
  try {
    s.reset(new LiveSource(options));
  } catch (const std::bad_alloc&) {
    return Status::IoError("cannot reserve address space for " + std::to_string(options.capacity_events) +
                           " live events");
  }
  LiveSource* p = s.get();
  s->thread_ = std::thread([p, stream] { stream ? p->run_stream() : p->run_file(); });
  return s;
}

LiveSource::~LiveSource() {
  stop();
  if (thread_.joinable()) thread_.join();
}

void LiveSource::stop() { stop_ = true; }

LiveStatus LiveSource::status() const {
  std::lock_guard<std::mutex> lock(mu_);
  return status_;
}

std::vector<LiveMessage> LiveSource::take_messages() {
  std::lock_guard<std::mutex> lock(mu_);
  return std::exchange(messages_, {});
}
std::vector<io::Trigger> LiveSource::take_triggers() {
  std::lock_guard<std::mutex> lock(mu_);
  return std::exchange(new_triggers_, {});
}
std::vector<io::ImuSample> LiveSource::take_imu() {
  std::lock_guard<std::mutex> lock(mu_);
  return std::exchange(new_imu_, {});
}
std::vector<std::pair<uint64_t, int64_t>> LiveSource::take_arrivals() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::pair<uint64_t, int64_t>> out(arrivals_.begin(), arrivals_.end());
  arrivals_.clear();
  return out;
}
std::vector<io::Trigger> LiveSource::all_triggers() const {
  std::lock_guard<std::mutex> lock(mu_);
  return triggers_;
}
std::vector<io::ImuSample> LiveSource::all_imu() const {
  std::lock_guard<std::mutex> lock(mu_);
  return imu_;
}

bool LiveSource::done() const {
  std::lock_guard<std::mutex> lock(mu_);
  const LiveState s = status_.state;
  return s == LiveState::kFinished || s == LiveState::kFailed || s == LiveState::kStopped;
}

bool LiveSource::wait_done(int timeout_ms) const {
  std::unique_lock<std::mutex> lock(mu_);
  return done_cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] {
    const LiveState s = status_.state;
    return s == LiveState::kFinished || s == LiveState::kFailed || s == LiveState::kStopped;
  });
}

void LiveSource::message(bool error, const std::string& text) {
  (error ? LogWarn("{}", text) : LogInfo("{}", text));
  std::lock_guard<std::mutex> lock(mu_);
  messages_.push_back({error, text});
}

void LiveSource::set_state(LiveState s) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    status_.state = s;
  }
  done_cv_.notify_all();
}

namespace {

// Feeds one piece to the decoder (made from the first bytes), keeping the
// source's counters; shared by files and streams.
struct Feeder {
  std::string name;
  io::ReadOptions read;
  std::unique_ptr<StreamDecoder> dec;
  std::string head;

  Status feed(const uint8_t* d, size_t n, io::DecodeSink& sink, bool at_end) {
    if (!dec) {
      if (n > 0) head.append(reinterpret_cast<const char*>(d), n);
      if (head.size() < kStreamSniffBytes && !at_end) return Status::Ok();
      auto made = MakeStreamDecoder(head.substr(0, 64), read, name);
      if (!made.ok()) return made.status();
      dec = std::move(made).value();
      const std::string h = std::exchange(head, {});
      return dec->feed(reinterpret_cast<const uint8_t*>(h.data()), h.size(), sink);
    }
    return dec->feed(d, n, sink);
  }
};

// The stats sink in front of the others, made at the first decoded piece (when
// the header, and so the geometry it checks against, is known).
class LazyStats final : public io::DecodeSink {
 public:
  LazyStats(io::DecodeSink* next, const Feeder* feeder) : next_(next), feeder_(feeder) {}
  Status on_events(const Event* e, size_t n) override { return get().on_events(e, n); }
  Status on_triggers(const io::Trigger* t, size_t n) override { return get().on_triggers(t, n); }
  Status on_imu(const io::ImuSample* s, size_t n) override { return get().on_imu(s, n); }
  Status finish(io::SourceInfo* info) { return get().finish(info); }

 private:
  io::StatsSink& get() {
    if (!stats_) {
      const io::SourceInfo& i = feeder_->dec->info();
      stats_ = std::make_unique<io::StatsSink>(next_, i.width, i.height);
    }
    return *stats_;
  }
  io::DecodeSink* next_;
  const Feeder* feeder_;
  std::unique_ptr<io::StatsSink> stats_;
};

}  // namespace

void LiveSource::run_file() {
  const std::string& path = opts_.input;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    message(true, path + ": " + std::strerror(errno));
    set_state(LiveState::kFailed);
    return;
  }
  struct stat st0 {};
  ::fstat(fd, &st0);
  std::unique_ptr<io::CacheWriter> cache;
  std::string cache_path;
  if (opts_.cache) {
    auto id = io::IdentifySource(path, opts_.read.decode_key());
    if (id.ok()) {
      cache_path = io::CachePathFor(*id, opts_.cache_dir.empty() ? io::DefaultCacheDir() : opts_.cache_dir);
      auto w = io::CacheWriter::Create(cache_path);
      if (w.ok()) cache = std::move(w).value();
      else message(true, w.status().message() + "; following without a cache");
    }
  }
  Sink sink(this, cache.get());
  Feeder feeder{path, opts_.read, nullptr, {}};
  LazyStats stats(&sink, &feeder);
  std::vector<uint8_t> buf(kReadBytes);
  uint64_t offset = 0;
  auto last_growth = std::chrono::steady_clock::now();
  LiveState end_state = LiveState::kStopped;
  bool damaged = false;
  while (!stop_) {
    const ssize_t k = ::pread(fd, buf.data(), buf.size(), static_cast<off_t>(offset));
    if (k < 0) {
      message(true, path + ": byte " + std::to_string(offset) + ": " + std::strerror(errno));
      end_state = LiveState::kFailed;
      break;
    }
    if (k > 0) {
      const int64_t arrival = NowNs();
      Status st = feeder.feed(buf.data(), static_cast<size_t>(k), stats, false);
      offset += static_cast<uint64_t>(k);
      last_growth = std::chrono::steady_clock::now();
      {
        std::lock_guard<std::mutex> lock(mu_);
        status_.bytes = offset;
        if (feeder.dec && feeder.dec->ready()) {
          status_.ready = true;
          const uint64_t c = sink.count_;
          status_.info.format = feeder.dec->info().format;
          status_.info.width = feeder.dec->info().width;
          status_.info.height = feeder.dec->info().height;
          status_.info.metadata = feeder.dec->info().metadata;
          status_.info.event_count = c;
          status_.info.on_events = sink.on_;
          status_.info.t_first_us = c ? sink.t_first_ : 0;
          status_.info.t_last_us = c ? sink.last_t_ : 0;
          if (arrivals_.size() < kMaxArrivals) arrivals_.emplace_back(c, arrival);
        }
        if (status_.state == LiveState::kWaiting || status_.state == LiveState::kStalled) status_.state = LiveState::kLive;
      }
      if (!st.ok()) {
        message(true, st.message() + " (the events before it are kept)");
        damaged = true;
        end_state = LiveState::kFailed;
        break;
      }
      if (static_cast<size_t>(k) == buf.size()) continue;  // more is there already
    }
    // At the end for now: has the file been replaced or cut?
    struct stat now {};
    if (::stat(path.c_str(), &now) != 0 || now.st_ino != st0.st_ino || now.st_dev != st0.st_dev) {
      message(true, path + ": the file was replaced or removed while it was followed; the " +
                        std::to_string(sink.count_) + " events read from the first one are kept");
      end_state = LiveState::kFailed;
      break;
    }
    if (static_cast<uint64_t>(now.st_size) < offset) {
      message(true, path + ": the file shrank from " + std::to_string(offset) + " to " + std::to_string(now.st_size) +
                        " bytes while it was followed; the events read before are kept, nothing after is mixed in");
      end_state = LiveState::kFailed;
      break;
    }
    const double idle = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_growth).count();
    if (opts_.idle_finish_s > 0 && idle >= opts_.idle_finish_s && static_cast<uint64_t>(now.st_size) == offset) {
      end_state = LiveState::kFinished;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(opts_.poll_ms));
  }
  ::close(fd);
  if (end_state == LiveState::kFinished) {
    Status fin = feeder.dec ? feeder.dec->finish() : feeder.feed(nullptr, 0, stats, true);
    if (fin.ok() && !feeder.dec) fin = Status::BadInput(path + ": the file stayed empty");
    // An AEDAT 4.0 file ends with its FileDataTable, which DV writes when it
    // closes the file (and then names it in the IOHeader): not a packet.
    if (!fin.ok() && feeder.dec && feeder.dec->info().format == "aedat4") {
      std::vector<uint8_t> head(1 << 16);
      const int f2 = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
      const ssize_t k = f2 >= 0 ? ::pread(f2, head.data(), head.size(), 0) : -1;
      if (f2 >= 0) ::close(f2);
      auto h = k > 0 ? io::ParseAedat4Header(head.data(), static_cast<size_t>(k)) : Result<io::Aedat4Header>(fin);
      if (h.ok() && h->table_pos >= 0 && static_cast<uint64_t>(h->table_pos) == feeder.dec->consumed()) fin = Status::Ok();
    }
    if (!fin.ok()) {
      message(true, fin.message() + " (the events before it are kept)");
      damaged = true;
    }
    if (cache && feeder.dec && !damaged) {
      io::SourceInfo info = feeder.dec->info();
      info.path = path;
      Status st = stats.finish(&info);
      auto id = io::IdentifySource(path, opts_.read.decode_key());
      if (st.ok() && id.ok()) st = cache->finish(info, *id);
      if (st.ok() && !id.ok()) st = id.status();
      if (st.ok()) {
        std::lock_guard<std::mutex> lock(mu_);
        status_.cache_path = cache_path;
      } else {
        message(true, "the cache of " + path + " was not kept: " + st.message());
      }
    }
    char idle[32];
    std::snprintf(idle, sizeof idle, "%g", opts_.idle_finish_s);
    message(false, path + ": no growth for " + idle + " s: finished, " + std::to_string(sink.count_) + " events");
  }
  set_state(end_state);
}

void LiveSource::run_stream() {
  const TcpAddress addr = *ParseTcpUrl(opts_.input);
  Sink sink(this, nullptr);
  std::vector<uint8_t> buf(kReadBytes);
  int connections = 0;
  bool gap_open = false;
  int64_t gap_from = 0;
  uint64_t bytes = 0;
  LiveState end_state = LiveState::kStopped;
  bool said_unreachable = false;
  std::string last_error;
  while (!stop_) {
    auto sock = ConnectTcp(addr, opts_.connect_timeout_ms, &stop_);
    if (stop_) break;
    if (!sock.ok()) {
      if (!said_unreachable) message(true, sock.status().message() + (opts_.reconnect ? "; trying again" : ""));
      said_unreachable = true;
      if (!opts_.reconnect) {
        end_state = LiveState::kFailed;
        break;
      }
      set_state(LiveState::kReconnecting);
      std::this_thread::sleep_for(std::chrono::milliseconds(opts_.reconnect_ms));
      continue;
    }
    said_unreachable = false;
    ++connections;
    if (connections > 1 && last_error.empty()) message(false, addr.url() + ": connected again");
    Feeder feeder{addr.url(), opts_.read, nullptr, {}};
    LazyStats stats(&sink, &feeder);
    auto last_data = std::chrono::steady_clock::now();
    bool stalled = false;
    bool closed = false;
    Status broke;
    set_state(LiveState::kLive);
    while (!stop_) {
      auto k = RecvSome(*sock, buf.data(), buf.size(), 50);
      if (!k.ok()) {
        broke = k.status();
        break;
      }
      if (*k == kClosed) {
        closed = true;
        break;
      }
      if (*k == 0) {
        const double idle = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_data).count();
        if (!stalled && opts_.stall_s > 0 && idle >= opts_.stall_s) {
          stalled = true;
          message(true, addr.url() + ": no data for " + std::to_string(static_cast<int>(idle)) +
                            " s: the stream stalled (still connected, waiting)");
          set_state(LiveState::kStalled);
        }
        continue;
      }
      if (stalled) {
        stalled = false;
        message(false, addr.url() + ": data again");
        set_state(LiveState::kLive);
      }
      last_data = std::chrono::steady_clock::now();
      const int64_t arrival = NowNs();
      const uint64_t before = sink.count_;
      Status st = feeder.feed(buf.data(), static_cast<size_t>(*k), stats, false);
      bytes += static_cast<uint64_t>(*k);
      {
        std::lock_guard<std::mutex> lock(mu_);
        status_.bytes = bytes;
        status_.connections = connections;
        status_.dropped = sink.dropped_;
        if (gap_open && sink.count_ > before) {
          status_.gaps.push_back({gap_from, store_->data()[before].t_us});
          gap_open = false;
        }
        if (feeder.dec && feeder.dec->ready()) {
          if (!status_.ready) {
            status_.info.format = feeder.dec->info().format;
            status_.info.width = feeder.dec->info().width;
            status_.info.height = feeder.dec->info().height;
            status_.info.metadata = feeder.dec->info().metadata;
          }
          status_.ready = true;
          status_.info.event_count = sink.count_;
          status_.info.on_events = sink.on_;
          status_.info.t_first_us = sink.count_ ? sink.t_first_ : 0;
          status_.info.t_last_us = sink.count_ ? sink.last_t_ : 0;
          if (sink.count_ > before && arrivals_.size() < kMaxArrivals) arrivals_.emplace_back(sink.count_, arrival);
        }
      }
      if (!st.ok()) {
        broke = st;
        break;
      }
      if (sink.count_ > before) last_error.clear();  // data flows again: a new error is worth saying
    }
    if (stop_) break;
    // The connection ended: say how, keep what came. A close inside a record is a break.
    if (closed && broke.ok() && feeder.dec) {
      const Status fin = feeder.dec->finish();
      if (!fin.ok()) broke = fin;
    }
    if (!broke.ok()) {
      // A sender that sends the same garbage at every connection is said once.
      if (broke.message() != last_error) {
        message(true, broke.message() + "; the " + std::to_string(sink.count_) + " events received before are kept");
        last_error = broke.message();
      }
    } else if (closed) {
      message(false, addr.url() + ": the sender closed the stream");
    }
    if (sink.count_ > 0) {
      gap_open = true;
      gap_from = sink.last_t_;
    }
    if (!opts_.reconnect) {
      end_state = broke.ok() ? LiveState::kFinished : LiveState::kFailed;
      break;
    }
    set_state(LiveState::kReconnecting);
    for (int waited = 0; waited < opts_.reconnect_ms && !stop_; waited += 20)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  set_state(end_state);
}

Result<uint64_t> WriteReceived(const LiveSource& source, const std::string& path, const std::string& encoding,
                               uint64_t from_event) {
  const LiveStatus st = source.status();
  io::WriteInput in;
  const uint64_t n = source.store()->count();
  from_event = std::min(from_event, n);
  const EventSpan all = source.store()->span(n);
  in.events = all.subspan(from_event, n - from_event);
  const int64_t t0 = from_event > 0 && from_event < n ? all[from_event].t_us : INT64_MIN;
  for (const auto& t : source.all_triggers())
    if (t.t_us >= t0) in.triggers.push_back(t);
  for (const auto& m : source.all_imu())
    if (m.t_us >= t0) in.imu.push_back(m);
  std::stable_sort(in.triggers.begin(), in.triggers.end(),
                   [](const io::Trigger& a, const io::Trigger& b) { return a.t_us < b.t_us; });
  std::stable_sort(in.imu.begin(), in.imu.end(),
                   [](const io::ImuSample& a, const io::ImuSample& b) { return a.t_us < b.t_us; });
  in.width = st.info.width;
  in.height = st.info.height;
  in.metadata = st.info.metadata;
  io::WriteOptions w;
  w.encoding = encoding;
  SACCADE_RETURN_IF_ERROR(w.Check());
  SACCADE_RETURN_IF_ERROR(io::WriteByExtension(path, in, w));
  return static_cast<uint64_t>(in.events.size());
}

}  // namespace saccade::live
