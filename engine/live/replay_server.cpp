#include "engine/live/replay_server.h"

#include <algorithm>
#include <chrono>

#include "engine/core/log.h"
#include "engine/live/stream_encoder.h"

namespace saccade::live {

namespace {

template <class T>
std::vector<T> SliceOf(const std::vector<T>& v, int64_t t0, int64_t t1, int64_t shift) {
  const auto lo = std::lower_bound(v.begin(), v.end(), t0, [](const T& x, int64_t t) { return x.t_us < t; });
  const auto hi = std::lower_bound(lo, v.end(), t1, [](const T& x, int64_t t) { return x.t_us < t; });
  std::vector<T> out(lo, hi);
  for (T& x : out) x.t_us += shift;
  return out;
}

// What the stream's header says about the recording, and the encoder for it.
io::WriteInput AboutOf(const io::Recording& rec) {
  io::WriteInput about;
  about.width = rec.info.width;
  about.height = rec.info.height;
  about.metadata = rec.info.metadata;
  return about;
}

Result<std::unique_ptr<StreamEncoder>> EncoderFor(const io::Recording& rec, const ServeOptions& o) {
  return MakeStreamEncoder(o.format, AboutOf(rec), rec.info.t_last_us, o.compression);
}

}  // namespace

Result<std::unique_ptr<ReplayServer>> ReplayServer::Start(const io::Recording& rec, const ServeOptions& options) {
  if (!(options.speed >= 0)) return Status::InvalidArgument("--speed must be 0 (as fast as possible) or more");
  if (options.slice_us <= 0) return Status::InvalidArgument("the slice must be at least 1 us");
  if (rec.events.empty()) return Status::InvalidArgument(rec.info.path + ": no events to serve");
  auto enc = EncoderFor(rec, options);
  if (!enc.ok()) return enc.status();
  if (options.preencode && options.loop) return Status::InvalidArgument("--preencode and --loop do not go together");
  std::unique_ptr<ReplayServer> s(new ReplayServer(rec, options));
  if (options.preencode) SACCADE_RETURN_IF_ERROR(s->preencode());
  auto l = ListenTcp(options.host, options.port, &s->port_);
  if (!l.ok()) return l.status();
  s->listener_ = std::move(l).value();
  ReplayServer* p = s.get();
  s->acceptor_ = std::thread([p] { p->accept_loop(); });
  return s;
}

ReplayServer::~ReplayServer() {
  stop();
  if (acceptor_.joinable()) acceptor_.join();
  std::vector<std::thread> clients;
  {
    std::lock_guard<std::mutex> lock(mu_);
    clients.swap(clients_);
  }
  for (auto& t : clients)
    if (t.joinable()) t.join();
}

void ReplayServer::stop() { stop_ = true; }

ServeStats ReplayServer::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

void ReplayServer::accept_loop() {
  std::atomic<int> active{0};
  while (!stop_) {
    auto c = AcceptTcp(listener_, 100);
    if (!c.ok()) {
      LogWarn("serve: {}", c.status().message());
      continue;
    }
    if (!c->valid()) continue;
    if (active.load() >= opts_.max_clients) {
      LogWarn("serve: {} clients already; a new connection is refused", opts_.max_clients);
      continue;  // closes it
    }
    ++active;
    std::lock_guard<std::mutex> lock(mu_);
    clients_.emplace_back([this, &active, s = std::move(c).value()]() mutable {
      serve_client(std::move(s));
      --active;
    });
  }
  // The client threads use `active`: wait for them here.
  std::vector<std::thread> clients;
  {
    std::lock_guard<std::mutex> lock(mu_);
    clients.swap(clients_);
  }
  for (auto& t : clients)
    if (t.joinable()) t.join();
}


Status ReplayServer::preencode() {
  const io::WriteInput about = AboutOf(rec_);
  auto enc = EncoderFor(rec_, opts_);
  if (!enc.ok()) return enc.status();
  pre_header_ = (*enc)->header();
  const EventSpan all = rec_.events.span();
  for (int64_t t0 = all.front().t_us; t0 <= all.back().t_us; t0 += opts_.slice_us) {
    io::WriteInput slice = about;
    slice.events = all.slice(t0, t0 + opts_.slice_us);
    slice.triggers = SliceOf(rec_.triggers, t0, t0 + opts_.slice_us, 0);
    slice.imu = SliceOf(rec_.imu, t0, t0 + opts_.slice_us, 0);
    if (slice.events.empty() && slice.triggers.empty() && slice.imu.empty()) continue;
    PreSlice p{t0, slice.events.size(), {}};
    SACCADE_RETURN_IF_ERROR((*enc)->encode(slice, &p.bytes));
    pre_.push_back(std::move(p));
  }
  return Status::Ok();
}

void ReplayServer::serve_client(Socket s) {
  const io::WriteInput about = AboutOf(rec_);
  auto enc = EncoderFor(rec_, opts_);
  uint64_t events = 0, bytes = 0;
  const auto done = [&] {
    std::lock_guard<std::mutex> lock(mu_);
    ++stats_.clients;
    stats_.events_sent += events;
    stats_.bytes_sent += bytes;
    ++finished_;
  };
  if (!enc.ok()) {
    done();
    return;
  }
  if (opts_.preencode) {
    const auto start = std::chrono::steady_clock::now();
    const int64_t t_first = rec_.events.span().front().t_us;
    bool ok = SendAll(s, reinterpret_cast<const uint8_t*>(pre_header_.data()), pre_header_.size(), &stop_).ok();
    bytes += pre_header_.size();
    for (size_t k = 0; ok && k < pre_.size() && !stop_; ++k) {
      if (opts_.speed > 0)
        std::this_thread::sleep_until(start + std::chrono::microseconds(
                                                  static_cast<int64_t>((pre_[k].t0_us - t_first) / opts_.speed)));
      ok = SendAll(s, reinterpret_cast<const uint8_t*>(pre_[k].bytes.data()), pre_[k].bytes.size(), &stop_).ok();
      if (ok) {
        events += pre_[k].events;
        bytes += pre_[k].bytes.size();
      }
    }
    done();
    return;
  }
  std::string out = (*enc)->header();
  if (!SendAll(s, reinterpret_cast<const uint8_t*>(out.data()), out.size(), &stop_).ok()) {
    done();
    return;
  }
  bytes += out.size();
  const EventSpan all = rec_.events.span();
  const int64_t t_first = all.front().t_us, t_last = all.back().t_us;
  const int64_t period = t_last - t_first + opts_.slice_us;  // one pass, for --loop's clock
  const auto start = std::chrono::steady_clock::now();
  bool ok = true;
  for (int64_t pass = 0; ok && !stop_; ++pass) {
    const int64_t shift = pass * period;
    for (int64_t t0 = t_first; t0 <= t_last && !stop_; t0 += opts_.slice_us) {
      const int64_t t1 = t0 + opts_.slice_us;
      if (opts_.speed > 0) {
        const auto due = start + std::chrono::microseconds(static_cast<int64_t>((t0 - t_first + shift) / opts_.speed));
        std::this_thread::sleep_until(due);
      }
      io::WriteInput slice;
      slice.width = about.width;
      slice.height = about.height;
      std::vector<Event> shifted;
      const EventSpan ev = all.slice(t0, t1);
      if (shift == 0) {
        slice.events = ev;
      } else {
        shifted.assign(ev.begin(), ev.end());
        for (Event& e : shifted) e.t_us += shift;
        slice.events = EventSpan(shifted.data(), shifted.size());
      }
      slice.triggers = SliceOf(rec_.triggers, t0, t1, shift);
      slice.imu = SliceOf(rec_.imu, t0, t1, shift);
      if (slice.events.empty() && slice.triggers.empty() && slice.imu.empty()) continue;
      out.clear();
      if (!(*enc)->encode(slice, &out).ok()) {
        ok = false;
        break;
      }
      if (!SendAll(s, reinterpret_cast<const uint8_t*>(out.data()), out.size(), &stop_).ok()) {
        ok = false;  // the client went away
        break;
      }
      events += slice.events.size();
      bytes += out.size();
    }
    if (!opts_.loop) break;
  }
  done();
}

}  // namespace saccade::live
