// Writing a file so that a failure never harms what was there: the bytes go to a
// temporary file next to the target, which is flushed to disk and renamed over the
// target only when everything was written. A full disk, a read-only folder or a
// cancelled job leave the previous file as it was and no temporary behind.
//
// Large outputs (exports, the native cache) write on a thread of their own
// (Options::background): the producer fills the next 8 MiB buffer while the
// previous one goes to the kernel, so formatting and the system's copy overlap.
#pragma once

#include <condition_variable>
#include <cstdlib>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/status.h"

namespace saccade {

class AtomicFile {
 public:
  struct Options {
    // Write on a thread beside the producer, up to three buffers in flight.
    bool background = false;
    // fsync before the rename. A file whose contents are checked at every use
    // (the native cache, by its body checksum) can do without.
    bool durable = true;
    // Hold an exclusive flock on the temporary while writing, so that others can
    // tell a file being written from one abandoned (engine/io/cache_dir.h).
    bool lock = false;
    // Bypass the page cache (O_DIRECT) where the file system allows it: for
    // large exports nobody reads back at once, whose pages would otherwise be
    // allocated and copied into first. Falls back to buffered writing.
    bool direct = false;
  };

  explicit AtomicFile(std::string path);
  AtomicFile(std::string path, Options options);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  Status open();
  // Buffered; errors name the target path and the system's reason.
  Status write(const void* data, size_t n);
  Status write(const std::string& s) { return write(s.data(), s.size()); }
  // Room for at least `n` (at most kBufferBytes) bytes at the end of the buffer,
  // to format into directly; commit_space(k) then adds the k bytes written there.
  Result<char*> space(size_t n);
  Status commit_space(size_t k);
  // Overwrites n bytes at `offset` of what was written so far (a header that is
  // known only at the end).
  Status write_at(uint64_t offset, const void* data, size_t n);
  // Bytes written so far, buffered ones included.
  uint64_t size() const { return flushed_ + buf_.size; }
  static constexpr size_t kBufferBytes = size_t{1} << 23;
  // The temporary file's name (the target's until commit).
  const std::string& temporary_path() const { return tmp_; }
  // Flushes, syncs (if durable) and renames into place.
  Status commit();
  // Hands over the buffer and waits until everything is written.
  Status drain();

 private:
  Status flush();
  Status WriteAll(const char* data, size_t n);
  void WriterLoop();

  struct FreeAligned {
    void operator()(char* p) const { std::free(p); }
  };
  struct Buffer {
    std::unique_ptr<char, FreeAligned> data;  // 4096-aligned (O_DIRECT)
    size_t size = 0;
  };
  static Buffer NewBuffer() {
    return Buffer{std::unique_ptr<char, FreeAligned>(static_cast<char*>(std::aligned_alloc(4096, kBufferBytes))), 0};
  }

  std::string path_, tmp_;
  Options options_;
  int fd_ = -1;
  bool direct_ = false;  // fd_ has O_DIRECT
  Buffer buf_;
  uint64_t flushed_ = 0;
  bool committed_ = false;

  // The writing thread (Options::background).
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Buffer> queue_;   // handed over, in file order
  std::vector<Buffer> spare_;  // written, ready for reuse
  bool busy_ = false, stop_ = false;
  Status error_;
};

// The whole of `bytes` as the new content of `path`, atomically as above.
Status WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace saccade
