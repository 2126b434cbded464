#include "engine/io/open.h"

#include <cstring>
#include <fstream>
#include <limits>

#include "engine/core/event_buffer.h"
#include "engine/core/log.h"
#include "engine/core/ms_index.h"
#include "engine/io/cache_dir.h"
#include "engine/io/native_cache.h"
#include "engine/io/reader.h"
#include "engine/io/stats_sink.h"

namespace saccade::io {

bool IsCacheFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  return f.gcount() == 8 && std::memcmp(magic, kCacheMagic, 8) == 0;
}

namespace {

// A recording decoded into memory because its cache could not be written says so
// in its warnings (the workstation and `info` show them).
Result<std::unique_ptr<Recording>> InMemoryBecause(const Status& why, Result<std::unique_ptr<Recording>> r) {
  if (r.ok()) (*r)->info.warnings.push_back(why.message() + "; the recording is held in memory instead of the cache");
  return r;
}

Result<std::unique_ptr<Recording>> DecodeToMemory(EventReader& reader, const Progress& progress) {
  MemorySink mem;
  StatsSink stats(&mem, reader.info().width, reader.info().height);
  SACCADE_RETURN_IF_ERROR(reader.decode(stats, progress).WithContext(reader.info().path));
  auto rec = std::make_unique<Recording>();
  rec->info = reader.info();
  SACCADE_RETURN_IF_ERROR(stats.finish(&rec->info));
  rec->events = std::move(mem.events);
  rec->triggers = std::move(mem.triggers);
  rec->imu = std::move(mem.imu);
  rec->subpixel_xy = std::move(mem.subpixel_xy);
  return rec;
}

// Checks what decoding into memory checks (time order, the index's span) and
// keeps nothing.
class CheckingSink final : public DecodeSink {
 public:
  Status on_events(const Event* e, size_t n) override {
    if (n == 0) return Status::Ok();
    if (events_ == 0) first_t_ = e[0].t_us;
    const size_t sorted = FirstOutOfOrder(e, n, last_t_);
    // Of a sorted run, the last event is the farthest from the first one.
    if (sorted > 0 && e[sorted - 1].t_us - first_t_ > MsIndexBuilder::kMaxSpanUs)
      for (size_t i = 0; i < sorted; ++i)
        if (e[i].t_us - first_t_ > MsIndexBuilder::kMaxSpanUs)
          return MsIndexBuilder::SpanTooLong(events_ + i, e[i].t_us, first_t_);
    if (sorted < n)
      return EventBuffer::OutOfOrder(events_ + sorted, e[sorted].t_us, sorted > 0 ? e[sorted - 1].t_us : last_t_);
    last_t_ = e[n - 1].t_us;
    events_ += n;
    return Status::Ok();
  }

 private:
  uint64_t events_ = 0;
  int64_t first_t_ = 0, last_t_ = INT64_MIN;
};

}  // namespace

Result<SourceInfo> ScanRecording(const std::string& path, const ReadOptions& read, const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(read.Check());
  if (IsCacheFile(path)) {
    auto mapped = MapCache(path, nullptr);
    if (!mapped.ok()) return mapped.status();
    return (*mapped)->info;
  }
  auto reader = CreateReader(path, read);
  if (!reader.ok()) return reader.status();
  CheckingSink check;
  StatsSink stats(&check, (*reader)->info().width, (*reader)->info().height);
  SACCADE_RETURN_IF_ERROR((*reader)->decode(stats, progress).WithContext(path));
  SourceInfo info = (*reader)->info();
  SACCADE_RETURN_IF_ERROR(stats.finish(&info));
  return info;
}

Result<std::unique_ptr<Recording>> OpenRecording(const std::string& path, const OpenOptions& options,
                                                 const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(options.read.Check());
  if (IsCacheFile(path)) return MapCache(path, nullptr);

  auto id = IdentifySource(path, options.read.decode_key());
  if (!id.ok()) return id.status();
  const std::string cache_dir = options.cache_dir.empty() ? DefaultCacheDir() : options.cache_dir;
  std::string cache_path;
  if (options.use_cache) {
    cache_path = CachePathFor(*id, cache_dir);
    // The contents are checked beside the use, so that re-opening stays instant.
    auto cached = MapCache(cache_path, &id.value(), BodyCheck::kBackground);
    if (cached.ok()) {
      TouchCache(cache_path);  // the eviction order
      return cached;
    }
    if (cached.status().code() != StatusCode::kNotFound)
      LogInfo("rebuilding cache: {}", cached.status().message());
  }

  auto reader = CreateReader(path, options.read);
  if (!reader.ok()) return reader.status();
  if (!options.use_cache) return DecodeToMemory(**reader, progress);

  auto writer = CacheWriter::Create(cache_path, options.cache_past_page_cache);
  if (!writer.ok()) {
    LogWarn("{}; decoding into memory instead", writer.status().message());
    return InMemoryBecause(writer.status(), DecodeToMemory(**reader, progress));
  }
  StatsSink stats(writer->get(), (*reader)->info().width, (*reader)->info().height);
  SACCADE_RETURN_IF_ERROR((*reader)->decode(stats, progress).WithContext(path));
  SourceInfo info = (*reader)->info();
  SACCADE_RETURN_IF_ERROR(stats.finish(&info));
  const Status fin = (*writer)->finish(info, *id);
  if (!fin.ok()) {
    // A full disk or a read-only cache folder must not stop the user: decode again into memory.
    LogWarn("{}; decoding into memory instead", fin.message());
    auto again = CreateReader(path, options.read);
    if (!again.ok()) return again.status();
    return InMemoryBecause(fin, DecodeToMemory(**again, progress));
  }
  MaintainCache(cache_dir, cache_path);  // abandoned temporaries, the size limit (keeping this one)
  auto mapped = MapCache(cache_path, &id.value(), BodyCheck::kNone);  // hashed while written
  if (!mapped.ok()) return mapped.status();
  (*mapped)->from_cache = false;  // freshly decoded
  return mapped;
}

}  // namespace saccade::io
