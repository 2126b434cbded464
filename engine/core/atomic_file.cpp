#include "engine/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace saccade {

namespace {
constexpr size_t kBuffer = size_t{1} << 22;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp." + std::to_string(::getpid())) {}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(tmp_.c_str());
}

Status AtomicFile::open() {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return Status::IoError("cannot create " + tmp_ + ": " + std::strerror(errno));
  buf_.reserve(kBuffer);
  return Status::Ok();
}

Status AtomicFile::write(const void* p, size_t n) {
  const auto* c = static_cast<const char*>(p);
  buf_.insert(buf_.end(), c, c + n);
  return buf_.size() >= kBuffer ? flush() : Status::Ok();
}

Status AtomicFile::flush() {
  size_t off = 0;
  while (off < buf_.size()) {
    const ssize_t k = ::write(fd_, buf_.data() + off, buf_.size() - off);
    if (k < 0) {
      if (errno == EINTR) continue;
      return Status::IoError("writing " + path_ + ": " + std::strerror(errno));
    }
    off += static_cast<size_t>(k);
  }
  flushed_ += buf_.size();
  buf_.clear();
  return Status::Ok();
}

Status AtomicFile::write_at(uint64_t offset, const void* data, size_t n) {
  if (offset + n > size()) return Status::InvalidArgument("writing " + path_ + ": past what was written");
  SACCADE_RETURN_IF_ERROR(flush());
  if (::pwrite(fd_, data, n, static_cast<off_t>(offset)) != static_cast<ssize_t>(n))
    return Status::IoError("writing " + path_ + ": " + std::strerror(errno));
  return Status::Ok();
}

Status AtomicFile::commit() {
  if (fd_ < 0) return Status::IoError("writing " + path_ + ": the file was not opened");
  SACCADE_RETURN_IF_ERROR(flush());
  if (::fsync(fd_) != 0) return Status::IoError("flushing " + path_ + ": " + std::strerror(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) return Status::IoError("closing " + path_ + ": " + std::strerror(errno));
  if (::rename(tmp_.c_str(), path_.c_str()) != 0)
    return Status::IoError("cannot move " + tmp_ + " to " + path_ + ": " + std::strerror(errno));
  committed_ = true;
  return Status::Ok();
}

Status WriteFileAtomically(const std::string& path, const std::string& bytes) {
  AtomicFile f(path);
  SACCADE_RETURN_IF_ERROR(f.open());
  SACCADE_RETURN_IF_ERROR(f.write(bytes));
  return f.commit();
}

}  // namespace saccade
