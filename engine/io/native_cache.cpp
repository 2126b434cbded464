#include "engine/io/native_cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "engine/core/json_file.h"
#include "engine/core/log.h"
#include "engine/core/mapped_file.h"

namespace saccade::io {

namespace fs = std::filesystem;
static_assert(std::is_trivially_copyable<CacheHeader>::value, "CacheHeader is written as bytes");
static_assert(sizeof(CacheHeader) <= kCacheHeaderBytes, "CacheHeader must fit its block");

uint64_t Fnv1a64(const void* data, size_t n, uint64_t h) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

namespace {

constexpr uint64_t kP1 = 0x9E3779B185EBCA87ULL, kP2 = 0xC2B2AE3D27D4EB4FULL, kP3 = 0x165667B19E3779F9ULL;

inline uint64_t Rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
inline uint64_t Round(uint64_t acc, uint64_t w) { return Rotl(acc + w * kP2, 31) * kP1; }
inline uint64_t Word(const uint8_t* p) {
  uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
}

}  // namespace

void StreamHash64::update(const void* data, size_t n) {
  if (n == 0) return;  // an empty section may come with a null pointer (memcpy must not see it)
  const auto* p = static_cast<const uint8_t*>(data);
  total_ += n;
  if (pending_n_ > 0) {
    const size_t take = std::min(n, 32 - pending_n_);
    std::memcpy(pending_ + pending_n_, p, take);
    pending_n_ += take;
    p += take;
    n -= take;
    if (pending_n_ < 32) return;
    for (int k = 0; k < 4; ++k) lane_[k] = Round(lane_[k], Word(pending_ + 8 * k));
    pending_n_ = 0;
  }
  uint64_t a = lane_[0], b = lane_[1], c = lane_[2], d = lane_[3];
  for (; n >= 32; p += 32, n -= 32) {
    a = Round(a, Word(p));
    b = Round(b, Word(p + 8));
    c = Round(c, Word(p + 16));
    d = Round(d, Word(p + 24));
  }
  lane_[0] = a, lane_[1] = b, lane_[2] = c, lane_[3] = d;
  std::memcpy(pending_, p, n);
  pending_n_ = n;
}

uint64_t StreamHash64::digest() const {
  uint64_t h = Rotl(lane_[0], 1) + Rotl(lane_[1], 7) + Rotl(lane_[2], 12) + Rotl(lane_[3], 18);
  h ^= total_ * kP3;
  for (size_t i = 0; i < pending_n_; ++i) h = Rotl(h ^ (pending_[i] * kP3), 11) * kP1;
  h ^= h >> 33;
  h *= kP2;
  h ^= h >> 29;
  h *= kP3;
  h ^= h >> 32;
  return h;
}

uint64_t SourceIdentity::key() const {
  const std::string s = canonical_path + '\n' + decode_key + '\n' + std::to_string(kDecoderRevision);
  return Fnv1a64(s.data(), s.size());
}

Result<SourceIdentity> IdentifySource(const std::string& path, const std::string& decode_key) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Status::NotFound(path + ": no such file");
  SourceIdentity id;
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(fs::absolute(path), ec);
  id.canonical_path = ec ? path : canon.string();
  id.size = static_cast<uint64_t>(st.st_size);
  id.mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1'000'000'000LL + st.st_mtim.tv_nsec;
  id.decode_key = decode_key;
  return id;
}

std::string DefaultCacheDir() {
  if (const char* d = std::getenv("SACCADE_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "saccade").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "saccade").string();
  return (fs::temp_directory_path() / "saccade-cache").string();
}

std::string CachePathFor(const SourceIdentity& id, const std::string& cache_dir) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(id.key()));
  std::string name = fs::path(id.canonical_path).filename().string();
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  if (name.size() > 80) name.resize(80);
  return (fs::path(cache_dir) / (std::string(hex) + "-" + name + kCacheExtension)).string();
}

// ----------------------------------------------------------------- writer

Result<std::unique_ptr<CacheWriter>> CacheWriter::Create(const std::string& final_path, bool past_page_cache) {
  std::error_code ec;
  const fs::path dir = fs::path(final_path).parent_path();
  if (!dir.empty()) fs::create_directories(dir, ec);
  if (ec) return Status::IoError("cannot create cache folder " + dir.string() + ": " + ec.message());
  std::unique_ptr<CacheWriter> w(new CacheWriter());
  // Written on a thread of its own; hashed here, as the bytes are handed over
  // (still in the processor's caches, and off the writing thread, which the
  // kernel's copy into the page cache keeps busy). No fsync: a cache torn by a
  // crash fails its body checksum at the next open and is rebuilt.
  AtomicFile::Options o;
  o.background = true;
  o.durable = false;
  o.lock = true;
  o.direct = past_page_cache;
  w->file_ = std::make_unique<AtomicFile>(final_path, std::move(o));
  SACCADE_RETURN_IF_ERROR(w->file_->open());
  // Reserve the header block; it is written last.
  std::vector<uint8_t> zeros(kCacheHeaderBytes, 0);
  SACCADE_RETURN_IF_ERROR(w->file_->write(zeros.data(), zeros.size()));
  return w;
}

CacheWriter::~CacheWriter() = default;

Status CacheWriter::on_events(const Event* e, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (e[i].t_us < last_t_) return EventBuffer::OutOfOrder(events_ + i, e[i].t_us, last_t_);
    last_t_ = e[i].t_us;
    if (!index_.add(e[i].t_us, events_ + i))
      return MsIndexBuilder::SpanTooLong(events_ + i, e[i].t_us, index_.first_t_us());
  }
  events_ += n;
  return WriteBody(e, n * sizeof(Event));
}

Status CacheWriter::WriteBody(const void* data, size_t n) {
  body_hash_.update(data, n);
  return file_->write(data, n);
}

Status CacheWriter::on_subpixel(const float* xy, size_t n) {
  subpixel_.insert(subpixel_.end(), xy, xy + 2 * n);
  return Status::Ok();
}
Status CacheWriter::on_triggers(const Trigger* t, size_t n) {
  triggers_.insert(triggers_.end(), t, t + n);
  return Status::Ok();
}
Status CacheWriter::on_imu(const ImuSample* s, size_t n) {
  imu_.insert(imu_.end(), s, s + n);
  return Status::Ok();
}

Status CacheWriter::finish(const SourceInfo& info, const SourceIdentity& id) {
  CacheHeader h;
  std::memset(&h, 0, sizeof(h));
  std::memcpy(h.magic, kCacheMagic, 8);
  h.version = kCacheVersion;
  h.header_bytes = kCacheHeaderBytes;
  h.source_size = id.size;
  h.source_mtime_ns = id.mtime_ns;
  h.source_key = id.key();
  h.width = static_cast<uint32_t>(info.width);
  h.height = static_cast<uint32_t>(info.height);
  h.event_count = events_;
  h.on_events = info.on_events;
  h.t_first_us = info.t_first_us;
  h.t_last_us = info.t_last_us;
  h.index_base_us = index_.base_us();
  h.index_bins = index_.bins().size();
  h.events_offset = kCacheHeaderBytes;
  // Every section goes into the body checksum in file order.
  const auto write = [this](const void* data, size_t n) { return WriteBody(data, n); };
  h.index_offset = file_->size();
  SACCADE_RETURN_IF_ERROR(write(index_.bins().data(), index_.bins().size() * sizeof(uint64_t)));
  h.triggers_offset = file_->size();
  h.trigger_count = triggers_.size();
  SACCADE_RETURN_IF_ERROR(write(triggers_.data(), triggers_.size() * sizeof(Trigger)));
  h.imu_offset = file_->size();
  h.imu_count = imu_.size();
  SACCADE_RETURN_IF_ERROR(write(imu_.data(), imu_.size() * sizeof(ImuSample)));
  h.subpixel_offset = file_->size();
  h.subpixel_count = subpixel_.size() / 2;
  SACCADE_RETURN_IF_ERROR(write(subpixel_.data(), subpixel_.size() * sizeof(float)));
  const std::string meta = DumpJson(nlohmann::json(info));
  h.meta_offset = file_->size();
  h.meta_bytes = meta.size();
  SACCADE_RETURN_IF_ERROR(write(meta.data(), meta.size()));
  h.complete = 1;
  SACCADE_RETURN_IF_ERROR(file_->drain());
  h.body_checksum = body_hash_.digest();
  h.header_checksum = Fnv1a64(&h, offsetof(CacheHeader, header_checksum));
  SACCADE_RETURN_IF_ERROR(file_->write_at(0, &h, sizeof(h)));
  return file_->commit();
}

// ----------------------------------------------------------------- reader

namespace {

bool SectionFits(uint64_t offset, uint64_t count, uint64_t elem, uint64_t file_size) {
  if (offset > file_size) return false;
  if (elem != 0 && count > (file_size - offset) / elem) return false;
  return true;
}

}  // namespace

Status CheckCacheBody(const std::string& path, uint64_t fs_size, uint64_t expected, const std::atomic<bool>* stop) {
  // pread, not the mapping: mapped pages would count as the process's memory
  // (a 5 GB cache, 5 GB of RSS); the page cache does not.
  const auto bad = [&](const std::string& why) { return Status::BadInput(path + ": damaged cache file: " + why); };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(path + ": " + std::strerror(errno));
  StreamHash64 body;
  std::vector<uint8_t> buf(8u << 20);
  uint64_t at = kCacheHeaderBytes;
  while (at < fs_size) {
    if (stop && stop->load(std::memory_order_relaxed)) {
      ::close(fd);
      return Status::Cancelled();
    }
    const ssize_t n = ::pread(fd, buf.data(), std::min<uint64_t>(buf.size(), fs_size - at), static_cast<off_t>(at));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return bad("could not be read to the end");
    }
    body.update(buf.data(), static_cast<size_t>(n));
    at += static_cast<uint64_t>(n);
  }
  ::close(fd);
  if (body.digest() != expected)
    return bad("contents checksum mismatch (the events or the index changed after the cache was written)");
  return Status::Ok();
}

namespace {

// The body check on its own thread; a damaged cache is deleted so that the next
// open rebuilds it (the mapping in use stays valid until it is unmapped).
class BackgroundCheck final : public CacheVerification {
 public:
  BackgroundCheck(std::string path, uint64_t size, uint64_t expected)
      : thread_([this, path, size, expected] {
          Status st = CheckCacheBody(path, size, expected, &stop_);
          if (!st.ok() && st.code() != StatusCode::kCancelled) {
            ::unlink(path.c_str());
            LogError("{}; it was deleted and is rebuilt at the next open", st.message());
          }
          {
            std::lock_guard<std::mutex> lock(m_);
            result_ = std::move(st);
            done_ = true;
          }
          cv_.notify_all();
        }) {}
  ~BackgroundCheck() override {
    stop_ = true;
    thread_.join();
  }
  Status wait() override {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait(lock, [this] { return done_; });
    return result_;
  }
  bool done() const override {
    std::lock_guard<std::mutex> lock(m_);
    return done_;
  }

 private:
  std::atomic<bool> stop_{false};
  mutable std::mutex m_;
  std::condition_variable cv_;
  bool done_ = false;
  Status result_;
  std::thread thread_;  // last: it starts once everything above exists
};

}  // namespace

Result<std::unique_ptr<Recording>> MapCache(const std::string& path, const SourceIdentity* expected, BodyCheck check) {
  auto mapped = MappedFile::Open(path);
  if (!mapped.ok()) return mapped.status();
  std::shared_ptr<const MappedFile> file = *mapped;
  const auto bad = [&](const std::string& why) { return Status::BadInput(path + ": damaged cache file: " + why); };
  if (file->size() < kCacheHeaderBytes) return bad("shorter than its 4096-byte header");
  CacheHeader h;
  std::memcpy(&h, file->data(), sizeof(h));
  if (std::memcmp(h.magic, kCacheMagic, 8) != 0) return bad("wrong magic (not a Saccade cache)");
  // Version 1 had no body checksum: its header checksum sits where the body's is now.
  // Such a cache of a source is rebuilt; one handed over as a recording (a
  // simulator session made before) is still read, without the body check.
  const bool v1 = h.version == 1 && !expected;
  if (h.version != kCacheVersion && !v1)
    return Status::Failure(path + ": cache version " + std::to_string(h.version) + " is not " +
                           std::to_string(kCacheVersion) + " (stale)");
  if (h.complete != 1) return bad("incomplete (the writer did not finish)");
  if (v1 ? h.body_checksum != Fnv1a64(&h, offsetof(CacheHeader, body_checksum))
         : h.header_checksum != Fnv1a64(&h, offsetof(CacheHeader, header_checksum)))
    return bad("header checksum mismatch");
  if (v1) check = BodyCheck::kNone;
  if (expected && (h.source_size != expected->size || h.source_mtime_ns != expected->mtime_ns ||
                   h.source_key != expected->key()))
    return Status::Failure(path + ": cache is stale (the source or the reading options changed)");
  const uint64_t fs_size = file->size();
  if (h.events_offset != kCacheHeaderBytes || !SectionFits(h.events_offset, h.event_count, sizeof(Event), fs_size) ||
      !SectionFits(h.index_offset, h.index_bins, 8, fs_size) ||
      !SectionFits(h.triggers_offset, h.trigger_count, sizeof(Trigger), fs_size) ||
      !SectionFits(h.imu_offset, h.imu_count, sizeof(ImuSample), fs_size) ||
      !SectionFits(h.subpixel_offset, h.subpixel_count, 8, fs_size) ||
      !SectionFits(h.meta_offset, h.meta_bytes, 1, fs_size))
    return bad("a section runs past the end of the file (" + std::to_string(fs_size) + " bytes)");
  if (h.index_offset != h.events_offset + h.event_count * sizeof(Event) || h.index_offset % 8 != 0)
    return bad("index does not follow the events");
  if ((h.event_count == 0) != (h.index_bins == 0)) return bad("index and event count disagree");
  if (h.meta_offset + h.meta_bytes != fs_size) return bad("the file does not end where its sections do");
  if (check == BodyCheck::kNow) SACCADE_RETURN_IF_ERROR(CheckCacheBody(path, fs_size, h.body_checksum));
  if (h.width > static_cast<uint32_t>(kMaxSensorSide) || h.height > static_cast<uint32_t>(kMaxSensorSide))
    return bad("declares a " + std::to_string(h.width) + "x" + std::to_string(h.height) + " sensor");
  if (h.subpixel_count != 0 && h.subpixel_count != h.event_count)
    return bad("sub-pixel section has " + std::to_string(h.subpixel_count) + " entries for " +
               std::to_string(h.event_count) + " events");
  if (h.event_count > 0) {
    const auto* ix = reinterpret_cast<const uint64_t*>(file->data() + h.index_offset);
    const auto* ev = reinterpret_cast<const Event*>(file->data() + h.events_offset);
    const uint64_t expect_bins = static_cast<uint64_t>((h.t_last_us - h.index_base_us) / 1000) + 1;
    if (h.t_last_us < h.t_first_us || h.index_bins != expect_bins) return bad("index does not cover the time range");
    for (uint64_t k = 0; k < h.index_bins; ++k)
      if (ix[k] > h.event_count || (k > 0 && ix[k] < ix[k - 1])) return bad("index entry " + std::to_string(k) + " is invalid");
    if (ev[0].t_us != h.t_first_us || ev[h.event_count - 1].t_us != h.t_last_us)
      return bad("first or last event disagrees with the header's time range");
  }

  auto rec = std::make_unique<Recording>();
  try {
    const std::string meta(reinterpret_cast<const char*>(file->data() + h.meta_offset), h.meta_bytes);
    rec->info = nlohmann::json::parse(meta).get<SourceInfo>();
  } catch (const std::exception& e) {
    return bad(std::string("metadata is not valid JSON: ") + e.what());
  }
  rec->info.width = static_cast<int>(h.width);
  rec->info.height = static_cast<int>(h.height);
  rec->info.event_count = h.event_count;
  rec->info.on_events = h.on_events;
  rec->info.t_first_us = h.t_first_us;
  rec->info.t_last_us = h.t_last_us;
  auto events = EventBuffer::Map(file, h.events_offset, h.event_count, h.index_offset, h.index_bins, h.index_base_us);
  if (!events.ok()) return events.status();
  rec->events = std::move(events).value();
  const auto* tr = reinterpret_cast<const Trigger*>(file->data() + h.triggers_offset);
  rec->triggers.assign(tr, tr + h.trigger_count);
  const auto* im = reinterpret_cast<const ImuSample*>(file->data() + h.imu_offset);
  rec->imu.assign(im, im + h.imu_count);
  const auto* sp = reinterpret_cast<const float*>(file->data() + h.subpixel_offset);
  rec->subpixel_xy.assign(sp, sp + 2 * h.subpixel_count);
  rec->from_cache = true;
  rec->cache_path = path;
  if (check == BodyCheck::kBackground) rec->verification = std::make_shared<BackgroundCheck>(path, fs_size, h.body_checksum);
  return rec;
}

}  // namespace saccade::io
