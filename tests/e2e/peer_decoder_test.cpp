// RAW files written by Saccade, read back by OpenEB's standalone decoders (the
// peers in ../shared/peers/, compiled here into the build tree): event for event
// the same x, y, polarity and time, in the same order.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/event_buffer.h"
#include "engine/io/writers.h"
#include "tests/support/generators.h"
#include "tests/support/run_process.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

namespace fs = std::filesystem;

// Builds a peer decoder once per test run; "" (and the reason in *why) when it cannot.
std::string BuildPeer(const std::string& name, std::string* why) {
  const char* shared = std::getenv("SACCADE_SHARED_DIR");
  const fs::path src = fs::path(shared ? shared : "../shared") / "peers" / (name + ".cpp");
  if (!fs::exists(src)) {
    *why = src.string() + " is missing";
    return "";
  }
  const std::string exe = test::ScratchDir("peers-" + name) + "/" + name;
  const auto r = test::RunProcess({"/usr/bin/env", "g++", "-O2", "-std=c++17", src.string(), "-o", exe});
  if (r.exit_code != 0) {
    *why = "g++ failed: " + r.err;
    return "";
  }
  return exe;
}

// The peer's CSV ("x,y,p,t" lines after a "%geometry:" line) as events.
std::vector<Event> ReadPeerCsv(const std::string& path, std::string* geometry) {
  std::ifstream f(path);
  std::vector<Event> out;
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("%geometry:", 0) == 0) {
      *geometry = line.substr(10);
      continue;
    }
    long long x, y, p, t;
    char c1, c2, c3;
    std::istringstream ss(line);
    if (ss >> x >> c1 >> y >> c2 >> p >> c3 >> t)
      out.emplace_back(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), static_cast<int8_t>(p));
  }
  return out;
}

// Rows of runs (EVT 3.0 vectors), lone events, both polarities, a sensor clock
// far from 0 and a gap longer than the 24-bit time base's wrap.
std::vector<Event> Events() {
  std::vector<Event> ev;
  int64_t t = 11'750'970;
  for (int k = 0; k < 20000; ++k) {
    const uint16_t y = static_cast<uint16_t>((k * 37) % 720);
    const uint16_t x0 = static_cast<uint16_t>((k * 101) % 1260);
    for (int i = 0; i < 1 + k % 13; ++i) ev.emplace_back(t, static_cast<uint16_t>(x0 + i + (i > 5)), y, (k / 3) % 2);
    t += (k % 4 == 0) ? 0 : (k % 9 == 0 ? 5000 : 23);
    if (k == 9000) t += 20'000'000;
  }
  return ev;
}

void CheckPeer(const std::string& peer_name, const char* encoding) {
  std::string why;
  const std::string peer = BuildPeer(peer_name, &why);
  ASSERT_FALSE(peer.empty()) << why;
  const std::vector<Event> ev = Events();
  io::WriteInput in;
  in.events = EventSpan(ev.data(), ev.size());
  in.width = 1280;
  in.height = 720;
  const std::string dir = test::ScratchDir(encoding);
  io::WriteOptions o;
  o.encoding = encoding;
  ASSERT_TRUE(io::WriteByExtension(dir + "/saccade.raw", in, o).ok());
  const auto r = test::RunProcess({peer, dir + "/saccade.raw", dir + "/peer.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::string geometry;
  const std::vector<Event> back = ReadPeerCsv(dir + "/peer.csv", &geometry);
  EXPECT_EQ(geometry, "1280,720");
  ASSERT_EQ(back.size(), ev.size());
  for (size_t i = 0; i < ev.size(); ++i) ASSERT_EQ(back[i], ev[i]) << "event " << i;
}

TEST(PeerDecoderTest, OpenEbReadsSaccadesEvt3EventForEvent) {
  CheckPeer("metavision_evt3_raw_file_decoder", "evt3");
}

TEST(PeerDecoderTest, OpenEbReadsSaccadesEvt2EventForEvent) {
  CheckPeer("metavision_evt2_raw_file_decoder", "evt2");
}

}  // namespace
}  // namespace saccade
