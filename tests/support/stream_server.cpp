#include "tests/support/stream_server.h"

#include <chrono>

#include "engine/core/event_buffer.h"
#include "engine/live/stream_encoder.h"
#include "tests/support/generators.h"

namespace saccade::test {

ScriptedStreamServer::ScriptedStreamServer(std::vector<StreamSession> sessions) {
  auto l = live::ListenTcp("127.0.0.1", 0, &port_);
  if (l.ok()) listener_ = std::move(l).value();
  thread_ = std::thread([this, sessions = std::move(sessions)] {
    for (const auto& chunks : sessions) {
      Result<live::Socket> c = live::Socket();
      for (int i = 0; i < 100 && !(c.ok() && c->valid()); ++i) c = live::AcceptTcp(listener_, 50);
      if (!c.ok() || !c->valid()) return;
      for (const auto& [pause_ms, bytes] : chunks) {
        std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
        if (!live::SendAll(*c, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()).ok()) break;
      }
    }
  });
}

ScriptedStreamServer::~ScriptedStreamServer() { thread_.join(); }

Aedat4TestStream MakeAedat4TestStream(int64_t t0, int64_t t1) {
  Aedat4TestStream s;
  s.events = RandomEvents(static_cast<size_t>((t1 - t0) / 10), 64, 64, t0, t1, 9);
  io::WriteInput about;
  about.width = about.height = 64;
  auto enc = live::MakeStreamEncoder("aedat4", about, t1);
  if (!enc.ok()) return s;
  s.header = (*enc)->header();
  auto buf = EventBuffer::FromVector(s.events);
  for (int64_t t = t0; t < t1; t += 1000) {
    io::WriteInput slice = about;
    slice.events = buf->slice(t, t + 1000);
    std::string p;
    if ((*enc)->encode(slice, &p).ok()) s.packets.push_back(std::move(p));
  }
  return s;
}

}  // namespace saccade::test
