#include "engine/core/json_file.h"
#include "engine/io/isolated_reader.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <type_traits>
#include <vector>

#include "engine/core/log.h"
#include "engine/io/reader_util.h"

namespace saccade::io {

namespace {

// Messages from the child: a fixed header, then `bytes` of payload.
enum class Kind : uint32_t { kInfo = 1, kStatus, kEvents, kSubpixel, kTriggers, kImu, kProgress };
struct Header {
  Kind kind;
  uint32_t code;   // kStatus: the StatusCode
  uint64_t bytes;  // payload length
};
// A batch larger than this is not from a healthy child.
constexpr uint64_t kMaxPayload = uint64_t{1} << 30;

static_assert(std::is_trivially_copyable_v<Event> && std::is_trivially_copyable_v<Trigger> &&
              std::is_trivially_copyable_v<ImuSample>);

// ---- child side ----

bool WriteAll(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

class PipeWriter {
 public:
  explicit PipeWriter(int fd) : fd_(fd) {}
  // A parent that stopped listening (cancelled, or its sink failed) ends the child.
  void send(Kind kind, const void* data, size_t bytes, uint32_t code = 0) {
    const Header h{kind, code, bytes};
    if (!WriteAll(fd_, &h, sizeof h) || (bytes > 0 && !WriteAll(fd_, data, bytes))) ::_exit(1);
  }
  void send(Kind kind, const std::string& s, uint32_t code = 0) { send(kind, s.data(), s.size(), code); }
  void send_status(const Status& s) { send(Kind::kStatus, s.message(), static_cast<uint32_t>(s.code())); }
  void send_info(const SourceInfo& info) { send(Kind::kInfo, DumpJson(nlohmann::json(info))); }

 private:
  int fd_;
};

class PipeSink final : public DecodeSink {
 public:
  explicit PipeSink(PipeWriter* w) : w_(w) {}
  Status on_events(const Event* e, size_t n) override { return put(Kind::kEvents, e, n); }
  Status on_subpixel(const float* xy, size_t n) override { return put(Kind::kSubpixel, xy, 2 * n); }
  Status on_triggers(const Trigger* t, size_t n) override { return put(Kind::kTriggers, t, n); }
  Status on_imu(const ImuSample* s, size_t n) override { return put(Kind::kImu, s, n); }

 private:
  template <class T>
  Status put(Kind kind, const T* items, size_t n) {
    if (n > 0) w_->send(kind, items, n * sizeof(T));
    return Status::Ok();
  }
  PipeWriter* w_;
};

// Runs in the child: never returns.
// What every child does first.
void ChildSignals() {
  ::signal(SIGPIPE, SIG_IGN);
  // A fault kills this process plainly: no crash handler of the host program
  // (which may save its state or report a crash of its own) runs here.
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL})
    ::signal(sig, SIG_DFL);
}

[[noreturn]] void ChildMain(int fd, const std::string& path, const ReadOptions& opts, const ReaderFactory& create,
                            bool decode) {
  ChildSignals();
  PipeWriter out(fd);
  auto reader = create(path, opts);
  if (!reader.ok()) {
    out.send_status(reader.status());
    ::_exit(0);
  }
  if (decode) {
    PipeSink sink(&out);
    const Progress progress([&out](double f, const std::string& stage) {
      std::string payload(sizeof f, '\0');
      std::memcpy(payload.data(), &f, sizeof f);
      out.send(Kind::kProgress, payload + stage);
      return true;
    });
    const Status s = (*reader)->decode(sink, progress);
    out.send_info((*reader)->info());
    out.send_status(s);
  } else {
    out.send_info((*reader)->info());
    out.send_status(Status::Ok());
  }
  ::_exit(0);  // no atexit handlers or destructors of the parent's objects
}

// ---- parent side ----

// One child and the read end of its pipe; the destructor kills and reaps it.
class Child {
 public:
  // Runs `body` (which writes its messages to the fd and never returns) in a child.
  explicit Child(const std::function<void(int fd)>& body) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      error_ = std::string("cannot create a pipe: ") + std::strerror(errno);
      return;
    }
    ::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);  // fewer wake-ups for event batches
    pid_ = ::fork();
    if (pid_ == 0) {
      // The child has only this thread: a lock another thread held at the fork
      // (a log sink's, or the workstation's log dock) would never be released, so
      // the child logs nothing. The level is an atomic store, no lock.
      SetLogLevel(LogLevel::kOff);
      ::close(fds[0]);
      body(fds[1]);
      ::_exit(1);  // not reached: bodies end the child themselves
    }
    ::close(fds[1]);
    if (pid_ < 0) {
      ::close(fds[0]);
      error_ = std::string("cannot start a reader process: ") + std::strerror(errno);
      return;
    }
    fd_ = fds[0];
  }
  ~Child() {
    if (fd_ >= 0) ::close(fd_);
    if (pid_ > 0) {
      if (!reaped_) ::kill(pid_, SIGKILL);
      reap();
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  const std::string& error() const { return error_; }

  // Reads exactly n bytes. False at end of stream (the child ended or died), or
  // when `cancelled` turns true while waiting.
  bool read(void* data, size_t n, const Progress& progress) {
    char* p = static_cast<char*>(data);
    while (n > 0) {
      pollfd pfd{fd_, POLLIN, 0};
      const int ready = ::poll(&pfd, 1, 200);
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) {
        if (progress.cancelled()) return cancelled_ = true, false;
        continue;
      }
      const ssize_t r = ::read(fd_, p, n);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      p += r;
      n -= static_cast<size_t>(r);
    }
    return true;
  }
  bool cancelled() const { return cancelled_; }

  // Why the child ended without a final status: a crash inside the library (a
  // signal, or an exit code where a sanitizer caught the fault first).
  std::string death(const std::string& library) {
    ::kill(pid_, SIGKILL);  // a child that closed its pipe but is still running
    const int st = reap();
    std::string how;
    if (WIFSIGNALED(st)) {
      if (WTERMSIG(st) == SIGKILL) return library + " was stopped while reading the file";
      how = ::strsignal(WTERMSIG(st));
    } else {
      how = "exit code " + std::to_string(WEXITSTATUS(st));
    }
    return library + " crashed reading the file (" + how + "): the file is damaged or not what its structure declares";
  }

 private:
  int reap() {
    int st = 0;
    if (reaped_) return status_;
    while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    reaped_ = true;
    status_ = st;
    return st;
  }

  pid_t pid_ = -1;
  int fd_ = -1;
  bool reaped_ = false;
  bool cancelled_ = false;
  int status_ = 0;
  std::string error_;
};

// Reads a payload of `bytes` into a vector or string of trivially copyable items.
template <class Items>
bool ReadItems(Child& child, uint64_t bytes, Items* items, const Progress& progress) {
  using T = typename Items::value_type;
  if (bytes % sizeof(T) != 0) return false;
  items->resize(bytes / sizeof(T));
  return child.read(items->data(), bytes, progress);
}

// Reads the child's messages until its final status, forwarding data to `sink`
// (nullptr while only the header is read) and progress to `progress`.
Status Drain(Child& child, const std::string& path, const std::string& library, DecodeSink* sink,
             const Progress& progress, SourceInfo* info) {
  if (!child.error().empty()) return Status::IoError(path + ": " + child.error());
  std::vector<Event> events;
  std::vector<float> xy;
  std::vector<Trigger> triggers;
  std::vector<ImuSample> imu;
  std::string text;
  const auto broken = [&] {
    if (child.cancelled()) return CancelledReading(path);
    return Status::BadInput(path + ": " + child.death(library));
  };
  for (;;) {
    Header h{};
    if (!child.read(&h, sizeof h, progress) || h.bytes > kMaxPayload) return broken();
    Status forwarded;
    switch (h.kind) {
      case Kind::kEvents:
        if (!ReadItems(child, h.bytes, &events, progress)) return broken();
        if (sink) forwarded = sink->on_events(events.data(), events.size());
        break;
      case Kind::kSubpixel:
        if (!ReadItems(child, h.bytes, &xy, progress)) return broken();
        if (sink) forwarded = sink->on_subpixel(xy.data(), xy.size() / 2);
        break;
      case Kind::kTriggers:
        if (!ReadItems(child, h.bytes, &triggers, progress)) return broken();
        if (sink) forwarded = sink->on_triggers(triggers.data(), triggers.size());
        break;
      case Kind::kImu:
        if (!ReadItems(child, h.bytes, &imu, progress)) return broken();
        if (sink) forwarded = sink->on_imu(imu.data(), imu.size());
        break;
      case Kind::kProgress: {
        double f = 0;
        if (h.bytes < sizeof f || !ReadItems(child, h.bytes, &text, progress)) return broken();
        std::memcpy(&f, text.data(), sizeof f);
        if (!progress.report(f, text.substr(sizeof f))) return CancelledReading(path);
        break;
      }
      case Kind::kInfo: {
        if (!ReadItems(child, h.bytes, &text, progress)) return broken();
        const auto j = nlohmann::json::parse(text, nullptr, false);
        if (j.is_discarded()) return broken();
        *info = j.get<SourceInfo>();
        break;
      }
      case Kind::kStatus:
        if (!ReadItems(child, h.bytes, &text, progress)) return broken();
        return Status(static_cast<StatusCode>(h.code), text);
      default: return broken();
    }
    if (!forwarded.ok()) return forwarded;  // the sink's error (a full disk): the child is killed
  }
}

class IsolatedReader final : public EventReader {
 public:
  IsolatedReader(std::string path, ReadOptions opts, ReaderFactory create, std::string library, SourceInfo info)
      : path_(std::move(path)), opts_(std::move(opts)), create_(std::move(create)), library_(std::move(library)) {
    info_ = std::move(info);
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    Child child([&](int fd) { ChildMain(fd, path_, opts_, create_, /*decode=*/true); });
    return Drain(child, path_, library_, &sink, progress, &info_);
  }

 private:
  std::string path_;
  ReadOptions opts_;
  ReaderFactory create_;
  std::string library_;
};

}  // namespace

Result<std::unique_ptr<EventReader>> CreateIsolatedReader(const std::string& path, const ReadOptions& opts,
                                                          ReaderFactory create, const std::string& library) {
  SourceInfo info;
  {
    Child child([&](int fd) { ChildMain(fd, path, opts, create, /*decode=*/false); });
    SACCADE_RETURN_IF_ERROR(Drain(child, path, library, nullptr, Progress(), &info));
  }
  return std::unique_ptr<EventReader>(
      new IsolatedReader(path, opts, std::move(create), library, std::move(info)));
}

Status RunIsolated(const std::function<Status()>& work, const std::string& path, const std::string& library) {
  Child child([&](int fd) {
    ChildSignals();
    PipeWriter out(fd);
    out.send_status(work());
    ::_exit(0);
  });
  SourceInfo unused;
  return Drain(child, path, library, nullptr, Progress(), &unused);
}

}  // namespace saccade::io
