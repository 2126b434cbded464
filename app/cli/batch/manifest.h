// A batch's list of sequences: a folder (every session.saccade, and every event
// recording not inside a session's folder, below it) or a CSV / YAML list with
// optional per-sequence overrides. Relative paths resolve against the manifest.
#pragma once

#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::cli::batch {

struct ManifestEntry {
  std::string name;   // unique, file-name safe: the path relative to the manifest
  std::string path;   // absolute
  std::string where;  // "manifest.csv line 4" (for messages)
  // Per-sequence overrides, each one option of the task's command
  // ("--box", "1,2,3,4"); files already resolved against the manifest.
  std::vector<std::string> args;
  std::string error;  // a bad entry (missing file, bad override): its task fails with this
};

struct Manifest {
  std::string source;  // the manifest's absolute path
  std::vector<ManifestEntry> entries;
};

// Fails only for a manifest that cannot be read at all (missing, not CSV / YAML,
// no `path` column, duplicate names); a bad entry carries its own error.
Result<Manifest> ReadManifest(const std::string& path);

// The CSV / YAML keys an entry may carry besides `path` and `name`.
const std::vector<std::string>& ManifestOverrideKeys();

}  // namespace saccade::cli::batch
