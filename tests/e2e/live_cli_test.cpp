// saccade-cli serve -> saccade-cli record, as two processes on loopback: every
// shared real recording and a generated scenario arrive event for event, in
// each stream format that can carry them; record's bad input and a serve that
// cannot start say why.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include "engine/core/process.h"
#include "engine/io/open.h"
#include "engine/session/open_input.h"
#include "tests/e2e/cli_runner.h"
#include "tests/support/test_data.h"

namespace saccade::test {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Starts `serve ARGS --port 0 --clients 1` and returns its pid and URL.
std::pair<pid_t, std::string> Serve(const std::vector<std::string>& args, const std::string& dir) {
  std::vector<std::string> argv = {SACCADE_CLI_PATH, "serve"};
  argv.insert(argv.end(), args.begin(), args.end());
  for (const char* a : {"--port", "0", "--clients", "1"}) argv.push_back(a);
  const std::string out = dir + "/serve.out", err = dir + "/serve.err";
  auto pid = Spawn(argv, out, err);
  EXPECT_TRUE(pid.ok());
  if (!pid.ok()) return {-1, ""};
  const std::regex url("tcp://127\\.0\\.0\\.1:[0-9]+");
  for (int i = 0; i < 1200; ++i) {  // a generated scenario takes a while the first time
    std::smatch m;
    const std::string text = Slurp(out);
    if (std::regex_search(text, m, url)) return {*pid, m.str()};
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ADD_FAILURE() << "serve printed no address: " << Slurp(err);
  ::kill(*pid, SIGTERM);
  Wait(*pid);
  return {-1, ""};
}

std::unique_ptr<io::Recording> Open(const std::string& path) {
  io::OpenOptions o;
  o.use_cache = false;
  auto r = OpenEventInput(path, o);
  EXPECT_TRUE(r.ok()) << path << ": " << r.status().message();
  return r.ok() ? std::move(r).value() : nullptr;
}

void ExpectSameEvents(const io::Recording& a, const io::Recording& b) {
  const EventSpan x = a.events.span(), y = b.events.span();
  ASSERT_EQ(x.size(), y.size());
  EXPECT_TRUE(std::equal(x.begin(), x.end(), y.begin()));
}

void RoundTrip(const std::string& input, const std::vector<std::string>& serve_args, const std::string& out_ext,
               const std::string& dir) {
  SCOPED_TRACE(input + " " + (serve_args.empty() ? "" : serve_args.back()) + " -> " + out_ext);
  std::vector<std::string> args = {input, "--speed", "0"};
  args.insert(args.end(), serve_args.begin(), serve_args.end());
  auto [pid, url] = Serve(args, dir);
  ASSERT_GT(pid, 0);
  const std::string out = dir + "/received" + out_ext;
  std::string o, e;
  const int rc = Cli({"record", url, "-o", out}, &o, &e);
  EXPECT_EQ(Wait(pid).code, 0);
  ASSERT_EQ(rc, 0) << e;
  EXPECT_NE(o.find("recorded "), std::string::npos) << o;
  auto src = Open(input), got = Open(out);
  ASSERT_TRUE(src && got);
  ExpectSameEvents(*src, *got);
}

TEST(LiveCliTest, EverySharedRealRecordingArrivesEventForEvent) {
  const std::string dir = ScratchDir("live_cli");
  for (const char* f : {"evt3_sample.raw", "evt2_sample.raw", "sample.aedat4", "sample_ncars.dat", "evt3_sample.npy",
                        "dvs128_blink/calibration_1.aedat", "dvs128_blink/calibration_2.aedat",
                        "dvs128_blink/calibration_3.aedat", "dvs128_blink/calibration_22.aedat",
                        "dvs128_blink/calibration_23.aedat", "dvs128_blink/calibration_24.aedat"})
    RoundTrip(RealData(f), {}, ".csv", dir);
  // The RAW stream formats, into RAW and HDF5 files.
  RoundTrip(RealData("evt3_sample.raw"), {"--format", "evt3"}, ".raw", dir);
  RoundTrip(RealData("evt2_sample.raw"), {"--format", "evt2"}, ".h5", dir);
  RoundTrip(RealData("sample.aedat4"), {"--compression", "lz4"}, ".h5", dir);
}

TEST(LiveCliTest, AGeneratedScenarioArrivesEventForEvent) {
  const std::string dir = ScratchDir("live_cli_demo");
  auto [pid, url] = Serve({"--demo", "drone-obstacle", "--demo-duration-s", "0.6", "--speed", "0"}, dir);
  ASSERT_GT(pid, 0);
  const std::string out = dir + "/received.h5";
  std::string o, e;
  const int rc = Cli({"record", url, "-o", out}, &o, &e);
  EXPECT_EQ(Wait(pid).code, 0);
  ASSERT_EQ(rc, 0) << e;
  const std::string served = Slurp(dir + "/serve.out");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(served, m, std::regex("serving (\\S+) "))) << served;
  auto src = Open(m[1].str()), got = Open(out);
  ASSERT_TRUE(src && got);
  ExpectSameEvents(*src, *got);
}

TEST(LiveCliTest, BadAddressesAndInputsAreRefusedWithAReason) {
  std::string o, e;
  EXPECT_EQ(Cli({"record", "tcp://127.0.0.1", "-o", "/tmp/x.csv"}, &o, &e), 2) << e;
  EXPECT_NE(e.find("names no port"), std::string::npos) << e;
  EXPECT_NE(Cli({"record", "/no/such/file.raw", "-o", "/tmp/x.csv"}, &o, &e), 0);
  EXPECT_NE(e.find("/no/such/file.raw"), std::string::npos) << e;
  EXPECT_EQ(Cli({"serve", RealData("sample.aedat4"), "--format", "evt2", "--port", "0"}, &o, &e), 2);
  EXPECT_NE(e.find("Unix-time"), std::string::npos) << e;
  EXPECT_EQ(Cli({"serve", "--port", "0"}, &o, &e), 2);
  EXPECT_NE(e.find("give INPUT or --demo"), std::string::npos) << e;
  // Nobody listening, no reconnect: nothing received, exit 1.
  EXPECT_EQ(Cli({"record", "tcp://127.0.0.1:9", "-o", "/tmp/x.csv"}, &o, &e), 1) << e;
}

}  // namespace
}  // namespace saccade::test
