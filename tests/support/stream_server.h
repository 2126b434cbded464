// A scripted TCP sender for live-stream tests: each session is one accepted
// connection, sent as a list of (pause in ms, bytes) and then closed.
#pragma once

#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "engine/core/event.h"
#include "engine/live/net.h"

namespace saccade::test {

using StreamSession = std::vector<std::pair<int, std::string>>;

class ScriptedStreamServer {
 public:
  explicit ScriptedStreamServer(std::vector<StreamSession> sessions);
  ~ScriptedStreamServer();  // joins: the script runs to its end (or no client came in 5 s)
  std::string url() const { return "tcp://127.0.0.1:" + std::to_string(port_); }

 private:
  live::Socket listener_;
  int port_ = 0;
  std::thread thread_;
};

// The AEDAT 4.0 network stream (DV's framing) of random 64x64 events in
// [t0, t1) us, 10 us apart on average: the header, and one packet per ms.
struct Aedat4TestStream {
  std::string header;
  std::vector<std::string> packets;
  std::vector<Event> events;
};
Aedat4TestStream MakeAedat4TestStream(int64_t t0_us, int64_t t1_us);

}  // namespace saccade::test
