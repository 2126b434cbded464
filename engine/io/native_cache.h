// The native cache: every format decodes once into this memory-mappable file;
// later opens map it without decoding. Layout (all little-endian):
//
//   [0, 4096)          CacheHeader (below), zero padded
//   events_offset      event_count x Event (16 bytes each), time-sorted
//   index_offset       index_bins x uint64: first event of each millisecond
//   triggers_offset    trigger_count x Trigger (16 bytes)
//   imu_offset         imu_count x ImuSample (40 bytes)
//   subpixel_offset    subpixel_count x 2 float (x, y), or none
//   meta_offset        meta_bytes of JSON: the SourceInfo (format, metadata, streams, warnings)
//
// The header is written last, after everything else is on disk, and the file is
// renamed into place, so a crash never leaves a cache that looks valid. A cache
// is used only if its magic, version, header checksum and the source's identity
// (canonical path, size, modification time, decoding options) all match.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/atomic_file.h"
#include "engine/core/ms_index.h"
#include "engine/io/decode_sink.h"
#include "engine/io/recording.h"

namespace saccade::io {

inline constexpr char kCacheMagic[8] = {'S', 'A', 'C', 'C', 'A', 'C', 'H', 'E'};
inline constexpr uint32_t kCacheVersion = 2;  // 2: the body checksum
inline constexpr uint32_t kCacheHeaderBytes = 4096;
inline constexpr const char* kCacheExtension = ".sxc";
// Part of every cache key: bump it whenever a decoder's output changes, so that
// caches written by the old decoder are rebuilt.
inline constexpr int kDecoderRevision = 5;  // 5: HDF5 files give their /triggers and /imu

struct CacheHeader {
  char magic[8];
  uint32_t version;
  uint32_t header_bytes;
  uint64_t source_size;      // bytes of the source file when decoded
  int64_t source_mtime_ns;   // its modification time
  uint64_t source_key;       // FNV-1a 64 of the canonical path and the decoding options
  uint32_t width, height;
  uint64_t event_count, on_events;
  int64_t t_first_us, t_last_us;
  int64_t index_base_us;
  uint64_t index_bins;
  uint64_t events_offset, index_offset;
  uint64_t triggers_offset, trigger_count;
  uint64_t imu_offset, imu_count;
  uint64_t subpixel_offset, subpixel_count;
  uint64_t meta_offset, meta_bytes;
  uint64_t complete;         // 1 once every section is written
  uint64_t body_checksum;    // StreamHash64 of every byte after the header block, in file order
  uint64_t header_checksum;  // FNV-1a 64 of the bytes before this field
};

// What identifies the source a cache was built from.
struct SourceIdentity {
  std::string canonical_path;
  uint64_t size = 0;
  int64_t mtime_ns = 0;
  std::string decode_key;  // ReadOptions::decode_key()
  uint64_t key() const;
};

Result<SourceIdentity> IdentifySource(const std::string& path, const std::string& decode_key);

// $SACCADE_CACHE_DIR, else $XDG_CACHE_HOME/saccade, else ~/.cache/saccade.
std::string DefaultCacheDir();
// <dir>/<16 hex digits of the identity's path hash>-<file name>.sxc
std::string CachePathFor(const SourceIdentity& id, const std::string& cache_dir);

uint64_t Fnv1a64(const void* data, size_t n, uint64_t seed = 0xcbf29ce484222325ULL);

// A 64-bit checksum of a byte stream, fed in pieces of any size (the result
// does not depend on how the stream is cut). Four independent lanes of
// multiply-rotate rounds over 8-byte words (the round of xxHash64) keep it near
// memory speed, so that a cache's contents are checked at every open.
class StreamHash64 {
 public:
  void update(const void* data, size_t n);
  uint64_t digest() const;

 private:
  uint64_t lane_[4] = {0x9E3779B185EBCA87ULL, 0xC2B2AE3D27D4EB4FULL, 0x165667B19E3779F9ULL, 0x85EBCA77C2B2AE63ULL};
  uint8_t pending_[32] = {};
  size_t pending_n_ = 0;
  uint64_t total_ = 0;
};

// A DecodeSink that streams events into a new cache file (under a temporary
// name) and builds the index on the way; finish() writes the rest and renames
// it into place. Memory stays bounded whatever the recording's size. With
// `past_page_cache`, the file is written with O_DIRECT where the file system
// allows it, for a caller that will not read the events back at once (see
// OpenOptions::cache_past_page_cache).
class CacheWriter final : public DecodeSink {
 public:
  static Result<std::unique_ptr<CacheWriter>> Create(const std::string& final_path, bool past_page_cache = false);
  ~CacheWriter() override;  // removes the temporary file unless finish() succeeded

  Status on_events(const Event* e, size_t n) override;
  Status on_subpixel(const float* xy, size_t n) override;
  Status on_triggers(const Trigger* t, size_t n) override;
  Status on_imu(const ImuSample* s, size_t n) override;

  // `info` must carry the final counts, time range and geometry.
  Status finish(const SourceInfo& info, const SourceIdentity& id);

 private:
  CacheWriter() = default;
  // Everything after the header goes through here: into the body checksum, then the file.
  Status WriteBody(const void* data, size_t n);

  StreamHash64 body_hash_;
  std::unique_ptr<AtomicFile> file_;  // temporary until finish() renames it into place
  uint64_t events_ = 0;
  int64_t last_t_ = INT64_MIN;
  MsIndexBuilder index_;
  std::vector<Trigger> triggers_;
  std::vector<ImuSample> imu_;
  std::vector<float> subpixel_;
};

// How MapCache checks the body (every byte after the header) against its checksum.
enum class BodyCheck {
  kNow,         // before returning (a read of the whole file at about memory speed)
  kBackground,  // on a thread beside the use (Recording::verification); a damaged
                // cache is logged and deleted, so the next open rebuilds it
  kNone,        // not at all (a cache this process has just written and hashed)
};

// Maps a cache file. With `expected`, a cache built from another source (or an
// older version of it) is reported as stale (kFailure) rather than used. A
// damaged file is kBadInput naming what is wrong.
Result<std::unique_ptr<Recording>> MapCache(const std::string& cache_path, const SourceIdentity* expected,
                                            BodyCheck check = BodyCheck::kNow);

// The body checksum of a cache file as stored, and as computed from its bytes
// (read with pread in 8 MiB pieces; `stop` is polled between pieces).
Status CheckCacheBody(const std::string& cache_path, uint64_t file_size, uint64_t expected,
                      const std::atomic<bool>* stop = nullptr);

}  // namespace saccade::io
