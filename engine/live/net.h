// The few TCP pieces live streams need (POSIX sockets: the engine stays free of Qt).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/core/status.h"

namespace saccade::live {

struct TcpAddress {
  std::string host;
  int port = 0;
  std::string url() const { return "tcp://" + host + ":" + std::to_string(port); }
};

// "tcp://HOST:PORT" (HOST a name, an IPv4 address or [IPv6]). InvalidArgument otherwise.
Result<TcpAddress> ParseTcpUrl(const std::string& url);
bool IsStreamUrl(const std::string& s);

// A socket that closes itself.
class Socket {
 public:
  Socket() = default;
  explicit Socket(int fd) : fd_(fd) {}
  ~Socket();
  Socket(Socket&& o) noexcept : fd_(o.release()) {}
  Socket& operator=(Socket&& o) noexcept;
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  int fd() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release() {
    const int f = fd_;
    fd_ = -1;
    return f;
  }
  void close();

 private:
  int fd_ = -1;
};

// Connects within `timeout_ms` (given up early when *stop). IoError naming the
// address and the reason.
Result<Socket> ConnectTcp(const TcpAddress& a, int timeout_ms, const std::atomic<bool>* stop = nullptr);
// Listens on host:port (port 0: any free one; *bound_port receives it).
Result<Socket> ListenTcp(const std::string& host, int port, int* bound_port);
// Waits up to timeout_ms for a connection; an invalid Socket when none came.
Result<Socket> AcceptTcp(const Socket& listener, int timeout_ms);

// Reads what is there (up to n bytes), waiting up to timeout_ms. Returns the
// bytes read: 0 on timeout; kClosed when the peer closed the connection.
inline constexpr long kClosed = -1;
Result<long> RecvSome(const Socket& s, uint8_t* buf, size_t n, int timeout_ms);
// Sends everything (waiting while the peer is slow); stops early when *stop.
// IoError when the peer went away.
Status SendAll(const Socket& s, const uint8_t* data, size_t n, const std::atomic<bool>* stop = nullptr);

}  // namespace saccade::live
