#include "engine/io/native_cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <type_traits>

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

Result<std::unique_ptr<CacheWriter>> CacheWriter::Create(const std::string& final_path) {
  std::error_code ec;
  const fs::path dir = fs::path(final_path).parent_path();
  if (!dir.empty()) fs::create_directories(dir, ec);
  if (ec) return Status::IoError("cannot create cache folder " + dir.string() + ": " + ec.message());
  std::unique_ptr<CacheWriter> w(new CacheWriter());
  w->file_ = std::make_unique<AtomicFile>(final_path);
  SACCADE_RETURN_IF_ERROR(w->file_->open());
  // Reserve the header block; it is written last.
  std::vector<uint8_t> zeros(kCacheHeaderBytes, 0);
  SACCADE_RETURN_IF_ERROR(w->file_->write(zeros.data(), zeros.size()));
  return w;
}

CacheWriter::~CacheWriter() = default;

Status CacheWriter::on_events(const Event* e, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (e[i].t_us < last_t_)
      return Status::BadInput("event " + std::to_string(events_ + i) + " at t=" + std::to_string(e[i].t_us) +
                              " us is older than the one before it at t=" + std::to_string(last_t_) + " us");
    last_t_ = e[i].t_us;
    if (!index_.add(e[i].t_us, events_ + i))
      return MsIndexBuilder::SpanTooLong(events_ + i, e[i].t_us, index_.first_t_us());
  }
  events_ += n;
  return file_->write(e, n * sizeof(Event));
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
  h.index_offset = file_->size();
  SACCADE_RETURN_IF_ERROR(file_->write(index_.bins().data(), index_.bins().size() * sizeof(uint64_t)));
  h.triggers_offset = file_->size();
  h.trigger_count = triggers_.size();
  SACCADE_RETURN_IF_ERROR(file_->write(triggers_.data(), triggers_.size() * sizeof(Trigger)));
  h.imu_offset = file_->size();
  h.imu_count = imu_.size();
  SACCADE_RETURN_IF_ERROR(file_->write(imu_.data(), imu_.size() * sizeof(ImuSample)));
  h.subpixel_offset = file_->size();
  h.subpixel_count = subpixel_.size() / 2;
  SACCADE_RETURN_IF_ERROR(file_->write(subpixel_.data(), subpixel_.size() * sizeof(float)));
  const std::string meta = nlohmann::json(info).dump();
  h.meta_offset = file_->size();
  h.meta_bytes = meta.size();
  SACCADE_RETURN_IF_ERROR(file_->write(meta.data(), meta.size()));
  h.complete = 1;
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

Result<std::unique_ptr<Recording>> MapCache(const std::string& path, const SourceIdentity* expected) {
  auto mapped = MappedFile::Open(path);
  if (!mapped.ok()) return mapped.status();
  std::shared_ptr<const MappedFile> file = *mapped;
  const auto bad = [&](const std::string& why) { return Status::BadInput(path + ": damaged cache file: " + why); };
  if (file->size() < kCacheHeaderBytes) return bad("shorter than its 4096-byte header");
  CacheHeader h;
  std::memcpy(&h, file->data(), sizeof(h));
  if (std::memcmp(h.magic, kCacheMagic, 8) != 0) return bad("wrong magic (not a Saccade cache)");
  if (h.version != kCacheVersion)
    return Status::Failure(path + ": cache version " + std::to_string(h.version) + " is not " +
                           std::to_string(kCacheVersion) + " (stale)");
  if (h.complete != 1) return bad("incomplete (the writer did not finish)");
  if (h.header_checksum != Fnv1a64(&h, offsetof(CacheHeader, header_checksum))) return bad("header checksum mismatch");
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
  return rec;
}

}  // namespace saccade::io
