// Saving annotations so that nothing is lost: atomic saves that refuse to
// overwrite a file someone else changed, and a journal beside the file that
// records every edit as it happens, so that after a crash the next start can
// recover the edits made since the last save.
//
// The journal (FILE.journal) is JSON lines: a header naming the content hash
// of the saved file it continues, then one line per command with the "after"
// state of each object it touched (and of the labels and cameras when they
// changed). Each line is written to the file when the command is made; sync()
// forces it to disk and the owner calls it at least once a second.
#pragma once

#include <cstdint>
#include <string>

#include "engine/annot/document.h"
#include "engine/core/status.h"

namespace saccade::annot {

// What a file on disk looked like when it was read or written.
struct DiskStamp {
  bool exists = false;
  uint64_t size = 0;
  int64_t mtime_ns = 0;
  uint64_t hash = 0;  // FNV-1a 64 of the content
  bool operator==(const DiskStamp& o) const {
    return exists == o.exists && size == o.size && mtime_ns == o.mtime_ns && hash == o.hash;
  }
};

Result<DiskStamp> StampOf(const std::string& path);

// Saccade JSON of `a` to `path`, atomically (temporary, fsync, rename). If the
// file is no longer as `expected` (another program saved it), nothing is
// written and the result is a Conflict unless `force`. `now` gets the new stamp.
Status SaveAnnotations(const std::string& path, const Annotations& a, const DiskStamp& expected, bool force,
                       DiskStamp* now);

std::string JournalPathFor(const std::string& annotation_path);

class Journal {
 public:
  Journal() = default;
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Starts a new journal at `path` for edits on top of the saved file `base`
  // (replacing any earlier journal).
  Status start(const std::string& path, const DiskStamp& base);
  // Writes the command's "after" states as one line.
  Status append(const Command& c);
  // Flushes the written lines to the disk (fdatasync) if any are pending.
  Status sync();
  // Deletes the journal (after a save made it redundant, or on a clean close).
  void discard();
  bool open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  uint64_t commands() const { return seq_; }
  bool pending() const { return pending_; }

 private:
  Status write_line(const std::string& line);
  std::string path_;
  int fd_ = -1;
  uint64_t seq_ = 0;
  bool pending_ = false;
};

struct Recovery {
  Annotations annotations;  // the saved file with the journal's edits on top
  uint64_t commands = 0;    // edits replayed
  bool torn_tail = false;   // the last line was cut short (the crash came mid-write) and was skipped
};

// Whether a journal is waiting next to `annotation_path`, with edits in it.
bool HasJournal(const std::string& annotation_path);
// Replays the journal onto the saved file. A journal that continues another
// version of the file than the one on disk is a Conflict (the edits would land
// on the wrong content); a damaged line before the last is BadInput with its line.
Result<Recovery> RecoverJournal(const std::string& annotation_path);

}  // namespace saccade::annot
