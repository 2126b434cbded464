#include "engine/core/atomic_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace saccade {

namespace {
constexpr size_t kBuffer = AtomicFile::kBufferBytes;
constexpr size_t kInFlight = 3;
}

AtomicFile::AtomicFile(std::string path) : AtomicFile(std::move(path), Options()) {}

AtomicFile::AtomicFile(std::string path, Options options)
    : path_(std::move(path)), tmp_(path_ + ".tmp." + std::to_string(::getpid())), options_(std::move(options)) {}

AtomicFile::~AtomicFile() {
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(tmp_.c_str());
}

Status AtomicFile::open() {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return Status::IoError("cannot create " + tmp_ + ": " + std::strerror(errno));
  if (options_.direct) direct_ = ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_DIRECT) == 0;
  if (options_.lock && ::flock(fd_, LOCK_EX) != 0)
    return Status::IoError("cannot lock " + tmp_ + ": " + std::strerror(errno));
  buf_ = NewBuffer();
  if (options_.background) thread_ = std::thread([this] { WriterLoop(); });
  return Status::Ok();
}

Status AtomicFile::write(const void* p, size_t n) {
  if (!buf_.data) return Status::IoError("writing " + path_ + ": the file was not opened");
  const auto* c = static_cast<const char*>(p);
  while (n > 0) {
    if (buf_.size == kBuffer) SACCADE_RETURN_IF_ERROR(flush());
    const size_t take = std::min(n, kBuffer - buf_.size);
    std::memcpy(buf_.data.get() + buf_.size, c, take);
    buf_.size += take;
    c += take;
    n -= take;
  }
  return buf_.size == kBuffer ? flush() : Status::Ok();
}

Result<char*> AtomicFile::space(size_t n) {
  if (!buf_.data) return Status::IoError("writing " + path_ + ": the file was not opened");
  if (n > kBuffer) return Status::InvalidArgument("writing " + path_ + ": more room asked than a buffer holds");
  if (buf_.size + n > kBuffer) SACCADE_RETURN_IF_ERROR(flush());
  return buf_.data.get() + buf_.size;
}

Status AtomicFile::commit_space(size_t k) {
  if (buf_.size + k > kBuffer) return Status::InvalidArgument("writing " + path_ + ": more bytes than space() gave");
  buf_.size += k;
  return buf_.size == kBuffer ? flush() : Status::Ok();
}

Status AtomicFile::WriteAll(const char* data, size_t n) {
  // O_DIRECT takes whole blocks only: a short tail (the file's end) goes through
  // the page cache; a file system that refuses O_DIRECT writes turns it off.
  if (direct_ && n % 4096 != 0) {
    const size_t whole = n / 4096 * 4096;
    SACCADE_RETURN_IF_ERROR(WriteAll(data, whole));
    direct_ = false;
    ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_DIRECT);
    data += whole;
    n -= whole;
  }
  size_t off = 0;
  while (off < n) {
    const ssize_t k = ::write(fd_, data + off, n - off);
    if (k < 0) {
      if (errno == EINTR) continue;
      if (errno == EINVAL && direct_) {
        direct_ = false;
        ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_DIRECT);
        continue;
      }
      return Status::IoError("writing " + path_ + ": " + std::strerror(errno));
    }
    off += static_cast<size_t>(k);
  }
  return Status::Ok();
}

void AtomicFile::WriterLoop() {
  std::unique_lock<std::mutex> lock(m_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (stop_) return;  // abandoned (the temporary file is removed): what is queued is not written
    Buffer b = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    const bool failed = !error_.ok();
    lock.unlock();
    Status st;
    if (!failed) st = WriteAll(b.data.get(), b.size);
    b.size = 0;
    lock.lock();
    if (!st.ok() && error_.ok()) error_ = st;
    spare_.push_back(std::move(b));
    busy_ = false;
    cv_.notify_all();
  }
}

Status AtomicFile::flush() {
  if (buf_.size == 0) return Status::Ok();
  if (!thread_.joinable()) {
    SACCADE_RETURN_IF_ERROR(WriteAll(buf_.data.get(), buf_.size));
    flushed_ += buf_.size;
    buf_.size = 0;
    return Status::Ok();
  }
  std::unique_lock<std::mutex> lock(m_);
  cv_.wait(lock, [this] { return queue_.size() + (busy_ ? 1 : 0) < kInFlight; });
  if (!error_.ok()) return error_;
  flushed_ += buf_.size;
  queue_.push_back(std::move(buf_));
  if (!spare_.empty()) {
    buf_ = std::move(spare_.back());
    spare_.pop_back();
  } else {
    buf_ = NewBuffer();
  }
  lock.unlock();
  cv_.notify_all();
  return Status::Ok();
}

Status AtomicFile::drain() {
  SACCADE_RETURN_IF_ERROR(flush());
  if (!thread_.joinable()) return Status::Ok();
  std::unique_lock<std::mutex> lock(m_);
  cv_.wait(lock, [this] { return queue_.empty() && !busy_; });
  return error_;
}

Status AtomicFile::write_at(uint64_t offset, const void* data, size_t n) {
  if (offset + n > size()) return Status::InvalidArgument("writing " + path_ + ": past what was written");
  SACCADE_RETURN_IF_ERROR(drain());
  // A patch (a header) is small and its memory not aligned: through the page cache.
  if (direct_) {
    direct_ = false;
    ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_DIRECT);
  }
  if (::pwrite(fd_, data, n, static_cast<off_t>(offset)) != static_cast<ssize_t>(n))
    return Status::IoError("writing " + path_ + ": " + std::strerror(errno));
  return Status::Ok();
}

Status AtomicFile::commit() {
  if (fd_ < 0) return Status::IoError("writing " + path_ + ": the file was not opened");
  SACCADE_RETURN_IF_ERROR(drain());
  if (options_.durable && ::fsync(fd_) != 0) return Status::IoError("flushing " + path_ + ": " + std::strerror(errno));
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
