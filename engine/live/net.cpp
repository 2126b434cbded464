#include "engine/live/net.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace saccade::live {

Result<TcpAddress> ParseTcpUrl(const std::string& url) {
  const std::string scheme = "tcp://";
  if (url.rfind(scheme, 0) != 0) return Status::InvalidArgument("'" + url + "' is not a tcp://HOST:PORT address");
  std::string rest = url.substr(scheme.size());
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  TcpAddress a;
  size_t colon;
  if (!rest.empty() && rest[0] == '[') {
    const size_t close = rest.find(']');
    if (close == std::string::npos) return Status::InvalidArgument("'" + url + "': unclosed [ in the address");
    a.host = rest.substr(1, close - 1);
    colon = close + 1;
    if (colon >= rest.size() || rest[colon] != ':') return Status::InvalidArgument("'" + url + "' names no port");
  } else {
    colon = rest.rfind(':');
    if (colon == std::string::npos) return Status::InvalidArgument("'" + url + "' names no port (tcp://HOST:PORT)");
    a.host = rest.substr(0, colon);
  }
  const std::string port = rest.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p <= 0 || p > 65535)
    return Status::InvalidArgument("'" + url + "': port '" + port + "' is not a number in 1..65535");
  if (a.host.empty()) return Status::InvalidArgument("'" + url + "' names no host");
  a.port = static_cast<int>(p);
  return a;
}

bool IsStreamUrl(const std::string& s) { return s.rfind("tcp://", 0) == 0; }

Socket::~Socket() { close(); }

Socket& Socket::operator=(Socket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.release();
  }
  return *this;
}

void Socket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

namespace {

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

}  // namespace

Result<Socket> ConnectTcp(const TcpAddress& a, int timeout_ms, const std::atomic<bool>* stop) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const std::string port = std::to_string(a.port);
  const int gai = ::getaddrinfo(a.host.c_str(), port.c_str(), &hints, &res);
  if (gai != 0) return Status::IoError(a.url() + ": cannot resolve '" + a.host + "': " + ::gai_strerror(gai));
  std::string why = "no address";
  for (addrinfo* ai = res; ai; ai = ai->ai_next) {
    Socket s(::socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, ai->ai_protocol));
    if (!s.valid()) {
      why = Errno("socket");
      continue;
    }
    int rc = ::connect(s.fd(), ai->ai_addr, ai->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
      pollfd p{s.fd(), POLLOUT, 0};
      // In slices, so that a stop request is not kept waiting for the timeout.
      rc = 0;
      for (int waited = 0; waited < timeout_ms && rc == 0; waited += 50) {
        if (stop && stop->load()) {
          ::freeaddrinfo(res);
          return Status::Cancelled("stopped");
        }
        rc = ::poll(&p, 1, std::min(50, timeout_ms - waited));
      }
      if (rc == 0) {
        why = "no answer within " + std::to_string(timeout_ms) + " ms";
        continue;
      }
      int err = 0;
      socklen_t len = sizeof err;
      ::getsockopt(s.fd(), SOL_SOCKET, SO_ERROR, &err, &len);
      if (err != 0) {
        errno = err;
        why = Errno("connect");
        continue;
      }
      rc = 0;
    }
    if (rc != 0) {
      why = Errno("connect");
      continue;
    }
    const int one = 1;
    ::setsockopt(s.fd(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    ::freeaddrinfo(res);
    return s;
  }
  ::freeaddrinfo(res);
  return Status::IoError(a.url() + ": " + why);
}

Result<Socket> ListenTcp(const std::string& host, int port, int* bound_port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  const std::string p = std::to_string(port);
  const int gai = ::getaddrinfo(host.c_str(), p.c_str(), &hints, &res);
  if (gai != 0) return Status::IoError("cannot resolve '" + host + "': " + ::gai_strerror(gai));
  std::string why = "no address";
  for (addrinfo* ai = res; ai; ai = ai->ai_next) {
    Socket s(::socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, ai->ai_protocol));
    if (!s.valid()) continue;
    const int one = 1;
    ::setsockopt(s.fd(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(s.fd(), ai->ai_addr, ai->ai_addrlen) != 0 || ::listen(s.fd(), 8) != 0) {
      why = Errno("bind");
      continue;
    }
    sockaddr_storage ss{};
    socklen_t len = sizeof ss;
    ::getsockname(s.fd(), reinterpret_cast<sockaddr*>(&ss), &len);
    if (bound_port)
      *bound_port = ss.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&ss)->sin6_port)
                                              : ntohs(reinterpret_cast<sockaddr_in*>(&ss)->sin_port);
    ::freeaddrinfo(res);
    return s;
  }
  ::freeaddrinfo(res);
  return Status::IoError("cannot listen on " + host + ":" + p + ": " + why);
}

Result<Socket> AcceptTcp(const Socket& listener, int timeout_ms) {
  pollfd p{listener.fd(), POLLIN, 0};
  const int rc = ::poll(&p, 1, timeout_ms);
  if (rc < 0 && errno != EINTR) return Status::IoError(Errno("poll"));
  if (rc <= 0) return Socket();
  Socket s(::accept4(listener.fd(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK));
  if (!s.valid()) return Socket();
  const int one = 1;
  ::setsockopt(s.fd(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return s;
}

Result<long> RecvSome(const Socket& s, uint8_t* buf, size_t n, int timeout_ms) {
  pollfd p{s.fd(), POLLIN, 0};
  const int rc = ::poll(&p, 1, timeout_ms);
  if (rc < 0 && errno != EINTR) return Status::IoError(Errno("poll"));
  if (rc <= 0) return 0L;
  const ssize_t k = ::recv(s.fd(), buf, n, 0);
  if (k == 0) return kClosed;
  if (k < 0) {
    if (errno == EAGAIN || errno == EINTR) return 0L;
    if (errno == ECONNRESET) return kClosed;
    return Status::IoError(Errno("recv"));
  }
  return static_cast<long>(k);
}

Status SendAll(const Socket& s, const uint8_t* data, size_t n, const std::atomic<bool>* stop) {
  size_t off = 0;
  while (off < n) {
    if (stop && stop->load()) return Status::Cancelled("stopped");
    const ssize_t k = ::send(s.fd(), data + off, n - off, MSG_NOSIGNAL);
    if (k > 0) {
      off += static_cast<size_t>(k);
      continue;
    }
    if (k < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{s.fd(), POLLOUT, 0};
      ::poll(&p, 1, 100);
      continue;
    }
    return Status::IoError(Errno("send"));
  }
  return Status::Ok();
}

}  // namespace saccade::live
