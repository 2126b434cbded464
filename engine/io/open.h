// Opening a recording: the one entry point the CLI and the GUI use. The first
// open decodes the source into the native cache; later opens map the cache.
#pragma once

#include <memory>
#include <string>

#include "engine/core/progress.h"
#include "engine/io/read_options.h"
#include "engine/io/recording.h"

namespace saccade::io {

struct OpenOptions {
  ReadOptions read;
  bool use_cache = true;   // false: decode into memory every time
  std::string cache_dir;   // "" = DefaultCacheDir()
  // Write a new cache past the page cache (O_DIRECT), for a caller that does not
  // read the events right after (`info`, which only prints the facts). Filling
  // the page cache with a recording's 16 bytes per event costs more than the disk
  // on a machine whose memory is cold, and evicts what others were using; a
  // later open reads the cache from the disk instead of memory.
  bool cache_past_page_cache = false;
  // Sessions may name files outside their own folder ("../x"); see ReadSessionFile.
  bool allow_outside_paths = false;
};

// Opens `path` (any readable event file, or a .sxc cache file itself). Fills
// info: counts, ON events, time range, geometry (inferred from the data with a
// warning when the file does not carry it), stream list. Decoding reports to
// `progress` and stops with kCancelled when it asks to.
// Whether `path` is a native cache file (by its magic).
bool IsCacheFile(const std::string& path);

Result<std::unique_ptr<Recording>> OpenRecording(const std::string& path, const OpenOptions& options,
                                                 const Progress& progress = Progress());

// What opening `path` without the cache would put in Recording::info, with the
// same checks, from one decoding pass that keeps no events (`info --no-cache`:
// memory stays bounded whatever the recording's size).
Result<SourceInfo> ScanRecording(const std::string& path, const ReadOptions& read, const Progress& progress = Progress());

}  // namespace saccade::io
