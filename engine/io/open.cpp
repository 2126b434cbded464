#include "engine/io/open.h"

#include <cstring>
#include <fstream>
#include <limits>

#include "engine/core/log.h"
#include "engine/io/cache_dir.h"
#include "engine/io/native_cache.h"
#include "engine/io/reader.h"

namespace saccade::io {

namespace {

// Counts what goes by, checks coordinates against a declared geometry, forwards.
class StatsSink final : public DecodeSink {
 public:
  StatsSink(DecodeSink* next, int width, int height) : next_(next), width_(width), height_(height) {}

  Status on_events(const Event* e, size_t n) override {
    if (n == 0) return Status::Ok();
    if (count_ == 0) t_first_ = e[0].t_us;
    const uint32_t w = width_ > 0 ? width_ : 0xFFFFFFFFu, h = height_ > 0 ? height_ : 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
      on_ += e[i].polarity > 0;
      max_x_ = std::max<int>(max_x_, e[i].x);
      max_y_ = std::max<int>(max_y_, e[i].y);
      if (e[i].x >= w || e[i].y >= h)
        return Status::BadInput("event " + std::to_string(count_ + i) + " at t=" + std::to_string(e[i].t_us) +
                                " us: (" + std::to_string(e[i].x) + ", " + std::to_string(e[i].y) +
                                ") lies outside the declared " + std::to_string(width_) + "x" +
                                std::to_string(height_) + " sensor (--size overrides the geometry)");
    }
    t_last_ = e[n - 1].t_us;
    count_ += n;
    return next_->on_events(e, n);
  }
  Status on_subpixel(const float* xy, size_t n) override { return next_->on_subpixel(xy, n); }
  Status on_triggers(const Trigger* t, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      tr_first_ = std::min(tr_first_, t[i].t_us);
      tr_last_ = std::max(tr_last_, t[i].t_us);
    }
    triggers_ += n;
    return next_->on_triggers(t, n);
  }
  Status on_imu(const ImuSample* s, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      imu_first_ = std::min(imu_first_, s[i].t_us);
      imu_last_ = std::max(imu_last_, s[i].t_us);
    }
    imu_ += n;
    return next_->on_imu(s, n);
  }

  // Completes the reader's header facts with what the data showed.
  Status finish(SourceInfo* info) const {
    info->event_count = count_;
    info->on_events = on_;
    info->t_first_us = count_ ? t_first_ : 0;
    info->t_last_us = count_ ? t_last_ : 0;
    if (info->width <= 0 || info->height <= 0) {
      info->width = count_ ? max_x_ + 1 : 0;
      info->height = count_ ? max_y_ + 1 : 0;
      info->geometry_from_data = true;
      info->warnings.push_back("the file gives no sensor size: using the largest coordinate + 1, " +
                               std::to_string(info->width) + "x" + std::to_string(info->height) +
                               " (--size overrides)");
    }
    info->streams.insert(info->streams.begin(), StreamInfo{"events", "events", count_, info->t_first_us, info->t_last_us});
    if (triggers_) info->streams.push_back(StreamInfo{"triggers", "triggers", triggers_, tr_first_, tr_last_});
    if (imu_) info->streams.push_back(StreamInfo{"imu", "imu", imu_, imu_first_, imu_last_});
    if (info->geometry_from_data && (info->width > kMaxSensorSide || info->height > kMaxSensorSide))
      return Status::BadInput(info->path + ": events reach (" + std::to_string(max_x_) + ", " + std::to_string(max_y_) +
                              "), beyond the largest sensor Saccade takes (" + std::to_string(kMaxSensorSide) + "x" +
                              std::to_string(kMaxSensorSide) + "); wrong columns or a damaged file?");
    return Status::Ok();
  }

 private:
  DecodeSink* next_;
  int width_, height_;
  uint64_t count_ = 0, on_ = 0, triggers_ = 0, imu_ = 0;
  int64_t t_first_ = 0, t_last_ = 0;
  int64_t tr_first_ = std::numeric_limits<int64_t>::max(), tr_last_ = std::numeric_limits<int64_t>::min();
  int64_t imu_first_ = std::numeric_limits<int64_t>::max(), imu_last_ = std::numeric_limits<int64_t>::min();
  int max_x_ = 0, max_y_ = 0;
};

bool IsCacheFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  return f.gcount() == 8 && std::memcmp(magic, kCacheMagic, 8) == 0;
}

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

}  // namespace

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

  auto writer = CacheWriter::Create(cache_path);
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
