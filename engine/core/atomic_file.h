// Writing a file so that a failure never harms what was there: the bytes go to a
// temporary file next to the target, which is flushed to disk and renamed over the
// target only when everything was written. A full disk, a read-only folder or a
// cancelled job leave the previous file as it was and no temporary behind.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  Status open();
  // Buffered; errors name the target path and the system's reason.
  Status write(const void* data, size_t n);
  Status write(const std::string& s) { return write(s.data(), s.size()); }
  // Overwrites n bytes at `offset` of what was written so far (a header that is
  // known only at the end).
  Status write_at(uint64_t offset, const void* data, size_t n);
  // Bytes written so far, buffered ones included.
  uint64_t size() const { return flushed_ + buf_.size(); }
  // Flushes, syncs and renames into place.
  Status commit();

 private:
  Status flush();
  std::string path_, tmp_;
  int fd_ = -1;
  std::vector<char> buf_;
  uint64_t flushed_ = 0;
  bool committed_ = false;
};

// The whole of `bytes` as the new content of `path`, atomically as above.
Status WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace saccade
