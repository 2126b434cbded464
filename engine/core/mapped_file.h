// Read-only memory mapping of a whole file (RAII). Pages are loaded on demand, so a
// file larger than RAM can be mapped and scrubbed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "engine/core/status.h"

namespace saccade {

class MappedFile {
 public:
  // Maps `path` read-only. An empty file maps to size() == 0 and data() == nullptr.
  static Result<std::shared_ptr<const MappedFile>> Open(const std::string& path);

  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }
  const std::string& path() const { return path_; }

  // Hints the kernel about the access pattern of [offset, offset + length).
  void advise_sequential(size_t offset, size_t length) const;
  void advise_random() const;
  // Drops the mapped pages wholly inside [offset, offset + length) from this
  // process (a decoder done with them; the kernel's page cache keeps the data and
  // a later access maps it again), so decoding a file does not add its size to
  // the process's resident memory.
  void release(size_t offset, size_t length) const;

 private:
  MappedFile() = default;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  std::string path_;
};

}  // namespace saccade
