// The session file (`session.saccade`, JSON): where a sequence's streams, rig,
// ground truth and annotations live, as paths relative to the session file,
// plus the scenario that generated it and view state. Every saccade-cli
// subcommand and the GUI accept a session file as INPUT.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade {

struct SessionFile {
  std::string path;    // the file itself (absolute after reading)
  std::string folder;  // its folder: relative entries resolve from here
  // Streams by role: "events", "frames", "imu", "depth", "odometry".
  std::map<std::string, std::string> sources;
  std::string rig;                             // rig JSON
  std::map<std::string, std::string> gt;       // "boxes", "ttc", "poses", "corners", "positions"
  std::string annotations;
  // Per stream role, microseconds added to its timestamps to put it on the event
  // camera's timeline (streams recorded without a shared clock, aligned by hand).
  std::map<std::string, int64_t> offsets_us;
  nlohmann::json board;                        // checkerboard description, if any
  nlohmann::json scenario;                     // {"name", "seed", "duration_s", "options"} when generated
  nlohmann::json view;                         // GUI state (playhead, layout), kept as is
  // Per stream role, how to read it: the io::ReadOptions fields that differ from
  // the defaults ({"events": {"columns": "x,y,p,t", "time_unit": "us"}}), e.g. a
  // headerless text file's column order chosen in the import dialog.
  std::map<std::string, nlohmann::json> read_options;

  // Absolute path of a relative entry ("" stays "").
  std::string resolve(const std::string& relative) const;
  std::string source(const std::string& role) const;  // resolved, "" if absent
  int64_t offset_us(const std::string& role) const;   // 0 if absent
  // The resolved "events" source, or BadInput naming the session when it has none.
  Result<std::string> events_source() const;

  // The entries that name files outside the session's folder, relative
  // ("../../home/x/.ssh/id") or absolute ("/some/other/folder/evil.json"), each as
  // `sources.events = ../x.raw`. A session from someone else must not reach (or,
  // through its annotations entry, have the workstation write) files its folder
  // does not hold without the user's consent. The check is lexical (a symbolic
  // link inside the folder may still lead elsewhere).
  std::vector<std::string> outside_entries() const;

  // `absolute` as an entry of this session: relative to its folder for a file
  // inside it, else absolute (an outside entry: see outside_entries).
  std::string entry_for(const std::string& absolute) const;
};

// The session `s` as it should be written at `new_path`: every relative entry
// re-expressed from the new file's folder with entry_for, so it still names the
// same file (absolute entries stay as they are). For "Save session as".
SessionFile RelocateSession(const SessionFile& s, const std::string& new_path);

inline constexpr const char* kSessionExtension = ".saccade";
// The largest per-stream offset a session may hold: a year in microseconds.
inline constexpr int64_t kMaxStreamOffsetUs = 31'536'000'000'000;

// True if `path` names a session file (by extension or by its first bytes).
bool IsSessionFile(const std::string& path);
// Refuses (BadInput, naming the entries) a session with outside_entries() unless
// `allow_outside_paths` (the CLI's --allow-outside-paths; the workstation asks).
Result<SessionFile> ReadSessionFile(const std::string& path, bool allow_outside_paths = false);
// Writes atomically (temporary file, then rename).
Status WriteSessionFile(const std::string& path, const SessionFile& s);

}  // namespace saccade
