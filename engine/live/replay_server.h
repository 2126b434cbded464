// ReplayServer: sends a recording over TCP at its own pace (or faster, or
// slower), as a camera's network output would: for demos without a camera and
// for tests of the live path. Every client gets the stream from its start, in
// slices of `slice_us`, each sent when the wall clock reaches its time (scaled
// by `speed`); with `loop`, the recording repeats with its clock carried on, so
// time never goes back.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/recording.h"
#include "engine/live/net.h"

namespace saccade::live {

struct ServeOptions {
  std::string host = "127.0.0.1";  // loopback unless asked otherwise
  int port = 0;                    // 0: any free port (see ReplayServer::port)
  double speed = 1.0;              // 2: twice real time; 0: as fast as the network takes it
  std::string format = "aedat4";   // aedat4, evt2, evt3
  std::string compression = "none";  // aedat4: none or lz4
  bool loop = false;
  int64_t slice_us = 1000;         // stream time per packet
  int max_clients = 8;             // at once
  // Encode every slice before serving (memory: about the stream's bytes), so that
  // sending is all the serving thread does: the pace holds at high event rates
  // on a machine that also runs the viewer. Not with `loop`.
  bool preencode = false;
};

struct ServeStats {
  uint64_t clients = 0;        // connections served (finished or dropped)
  uint64_t events_sent = 0;
  uint64_t bytes_sent = 0;
};

class ReplayServer {
 public:
  // Listens and starts accepting. `rec` must outlive the server.
  static Result<std::unique_ptr<ReplayServer>> Start(const io::Recording& rec, const ServeOptions& options);
  ~ReplayServer();  // stops, closes every connection and joins

  int port() const { return port_; }
  std::string url() const { return "tcp://" + opts_.host + ":" + std::to_string(port_); }
  void stop();
  ServeStats stats() const;
  // Clients whose stream has ended (sent to the end, or dropped).
  uint64_t finished_clients() const { return finished_.load(); }

 private:
  ReplayServer(const io::Recording& rec, const ServeOptions& o) : rec_(rec), opts_(o) {}
  void accept_loop();
  void serve_client(Socket s);
  Status preencode();

  const io::Recording& rec_;
  ServeOptions opts_;
  Socket listener_;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> finished_{0};
  std::thread acceptor_;
  mutable std::mutex mu_;
  std::vector<std::thread> clients_;
  ServeStats stats_;
  // With preencode: the header, and each slice's bytes with its start time and event count.
  std::string pre_header_;
  struct PreSlice {
    int64_t t0_us;
    uint64_t events;
    std::string bytes;
  };
  std::vector<PreSlice> pre_;
};

}  // namespace saccade::live
