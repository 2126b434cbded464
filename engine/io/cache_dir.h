// The cache folder as something a user can live with: abandoned temporaries
// (a first open killed half-way) are removed, and the folder stays under a size
// limit by evicting the caches used least recently.
//
// A cache writer holds an exclusive flock on its temporary file for as long as
// it writes; a temporary nobody holds belongs to a writer that is gone (killed,
// crashed, power lost), whatever its PID says, and is removed. Every use of a
// cache stamps its modification time, which orders the eviction.
//
// The limit: $SACCADE_CACHE_MAX_SIZE, else "max_bytes" in <cache dir>/settings.json
// (written by `saccade-cli cache limit` and the workstation's cache settings),
// else a tenth of the file system holding the folder, at least 1 GiB.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::io {

struct CacheEntry {
  std::string path;         // the .sxc file
  std::string source;       // the recording it was decoded from ("" when unreadable)
  uint64_t bytes = 0;
  int64_t last_used_ns = 0;  // nanoseconds since the epoch (the file's modification time)
  uint64_t events = 0;
};

struct CacheListing {
  std::string dir;
  std::vector<CacheEntry> entries;  // least recently used first
  uint64_t total_bytes = 0;
  uint64_t temporaries = 0;         // in-progress or abandoned temporaries
  uint64_t temporary_bytes = 0;
};

// Every cache file in `dir` (an absent folder lists as empty).
Result<CacheListing> ListCache(const std::string& dir);

// Removes the temporaries of writers that are gone; returns how many bytes it freed.
uint64_t RemoveAbandonedTemporaries(const std::string& dir);

struct PruneResult {
  uint64_t removed = 0;      // caches evicted
  uint64_t freed_bytes = 0;  // by them and by the abandoned temporaries removed
  uint64_t kept_bytes = 0;   // the caches left
};
// Removes the abandoned temporaries, then evicts least recently used caches
// until the folder holds at most `max_bytes`. `keep` (a cache just written or in
// use) is never evicted.
Result<PruneResult> PruneCache(const std::string& dir, uint64_t max_bytes, const std::string& keep = "");

// Removes every cache and abandoned temporary in `dir`.
Result<PruneResult> ClearCache(const std::string& dir);

// The limit as described above, and where it came from ("environment",
// "settings", "default").
struct CacheLimit {
  uint64_t bytes = 0;
  std::string origin;
};
CacheLimit CacheSizeLimit(const std::string& dir);
// Stores the limit in <dir>/settings.json (0 removes it: back to the default).
Status SetCacheSizeLimit(const std::string& dir, uint64_t bytes);

// Marks a cache as used now (for the eviction order); errors are ignored.
void TouchCache(const std::string& path);

// "20G", "500 MB", "1.5GiB", "123456" (bytes); binary multiples (K = 1024).
Result<uint64_t> ParseByteSize(const std::string& text);
std::string FormatByteSize(uint64_t bytes);

// What opening a recording does after writing a new cache: PruneCache to the
// folder's limit, keeping the new one. Failures are logged, never fatal.
void MaintainCache(const std::string& dir, const std::string& keep);

}  // namespace saccade::io
