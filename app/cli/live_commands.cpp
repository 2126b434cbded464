// saccade-cli serve INPUT|--demo SCENARIO [--port P] [--host H] [--speed S]
//                   [--format aedat4|evt2|evt3] [--compression none|lz4] [--loop] [--clients N]
// saccade-cli record URL -o FILE [--duration-s S] [--reconnect] [--encoding evt2|evt3]
//
// serve sends a recording (or a generated scenario) over TCP at real pace, for
// demos without a camera and for tests of live viewing; record writes what a
// stream sends to a file, without the GUI.
#include <chrono>
#include <csignal>
#include <iomanip>
#include <thread>

#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "engine/io/native_cache.h"
#include "engine/live/live_source.h"
#include "engine/live/net.h"
#include "engine/live/replay_server.h"
#include "engine/session/open_input.h"
#include "engine/sim/scenario.h"

namespace saccade::cli {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnStop(int) { g_stop = 1; }

class SignalScope {
 public:
  SignalScope() {
    g_stop = 0;
    std::signal(SIGINT, OnStop);
    std::signal(SIGTERM, OnStop);
  }
  ~SignalScope() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
};

class ServeCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("serve", "Send a recording (or a generated scenario) over TCP at real pace");
    sub_->add_option("INPUT", path_, "Recording or session to send");
    sub_->add_option("--demo", demo_, "Send this generated scenario instead (made once into the cache folder)");
    sub_->add_option("--seed", seed_, "--demo: random seed")->capture_default_str();
    sub_->add_option("--demo-duration-s", demo_duration_s_, "--demo: length of the scenario (default: its own)");
    sub_->add_option("--port", o_.port, "TCP port (0: any free one, printed)")->capture_default_str();
    sub_->add_option("--host", o_.host, "Address to listen on (loopback unless given)")->capture_default_str();
    sub_->add_option("--speed", o_.speed, "Pace: 1 real time, 2 twice as fast, 0 as fast as possible")
        ->capture_default_str();
    sub_->add_option("--format", o_.format, "Stream format: aedat4 (DV's network framing), evt2, evt3")
        ->check(CLI::IsMember({"aedat4", "evt2", "evt3"}))
        ->capture_default_str();
    sub_->add_option("--compression", o_.compression, "aedat4 packets: none or lz4")
        ->check(CLI::IsMember({"none", "lz4"}))
        ->capture_default_str();
    sub_->add_option("--slice-us", o_.slice_us, "Stream time per packet, us")->capture_default_str();
    sub_->add_flag("--loop", o_.loop, "Repeat the recording (its clock carries on)");
    sub_->add_flag("--preencode", o_.preencode,
                   "Encode the whole stream before serving, so that high rates keep their pace (memory: the stream)");
    sub_->add_option("--clients", clients_, "Exit after serving this many clients to the end (0: until Ctrl-C)")
        ->capture_default_str();
    sub_->add_option("--input-format", input_.open.read.format, "How to read INPUT (as --format of the other commands)")
        ->capture_default_str();
    sub_->add_option("--size", input_.size, "INPUT's sensor size WxH, where the file does not say");
    sub_->add_flag("--no-cache", input_.no_cache, "Decode INPUT into memory instead of the cache");
  }

  int Run() override {
    if (path_.empty() == demo_.empty()) return Fail(Status::InvalidArgument("give INPUT or --demo SCENARIO (one of them)"));
    std::string input = path_;
    if (!demo_.empty()) {
      const sim::Scenario* s = sim::FindScenario(demo_);
      if (!s) return Fail(Status::InvalidArgument("no scenario '" + demo_ + "'; see saccade-cli demo --list"));
      sim::ScenarioParams p;
      p.seed = seed_;
      p.duration_s = demo_duration_s_;
      std::ostringstream dir;
      dir << io::DefaultCacheDir() << "/demo/serve-" << demo_ << "-seed" << seed_;
      if (demo_duration_s_ > 0) dir << "-" << demo_duration_s_ << "s";
      TerminalProgress tp(ctx_.err, "generating " + demo_);
      const Status st = sim::GenerateOnce(*s, p, dir.str(), tp.progress());
      if (!st.ok()) return Fail(st);
      input = dir.str() + "/session.saccade";
    }
    if (const Status a = ApplyInputArgs(input_); !a.ok()) return Fail(a);
    TerminalProgress tp(ctx_.err, "opening");
    auto rec = OpenEventInput(input, input_.open, tp.progress());
    if (!rec.ok()) return Fail(rec.status());
    auto server = live::ReplayServer::Start(**rec, o_);
    if (!server.ok()) return Fail(server.status());
    const auto& i = (*rec)->info;
    ctx_.out << "serving " << input << " (" << i.event_count << " events, " << std::fixed << std::setprecision(3)
             << (i.t_last_us - i.t_first_us) * 1e-6 << " s) as " << o_.format << " on " << (*server)->url()
             << " at " << std::setprecision(2) << o_.speed << "x" << (o_.loop ? ", looping" : "") << std::endl;
    SignalScope signals;
    while (!g_stop) {
      if (clients_ > 0 && (*server)->finished_clients() >= static_cast<uint64_t>(clients_)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    (*server)->stop();
    const live::ServeStats st = (*server)->stats();
    server->reset();
    ctx_.err << "served " << st.clients << " client(s): " << st.events_sent << " events, " << st.bytes_sent
             << " bytes\n";
    return g_stop ? 130 : kExitOk;
  }

 private:
  std::string path_, demo_;
  unsigned seed_ = 1;
  double demo_duration_s_ = 0;
  int clients_ = 0;
  live::ServeOptions o_;
  InputArgs input_;
};

class RecordCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("record", "Write what an event stream (tcp://HOST:PORT) or a growing file sends to a file");
    sub_->add_option("URL", url_, "tcp://HOST:PORT, or a file still being written")->required();
    sub_->add_option("-o,--output", out_, "File to write (.csv, .h5, .raw)")->required();
    sub_->add_option("--duration-s", duration_s_, "Stop after this many seconds of wall time (0: when the stream ends)");
    sub_->add_flag("--reconnect", reconnect_, "After a drop, connect again (until --duration-s or Ctrl-C)");
    sub_->add_option("--encoding", encoding_, "RAW output: evt2 or evt3")
        ->check(CLI::IsMember({"evt2", "evt3"}))
        ->capture_default_str();
    sub_->add_option("--idle-s", idle_s_, "A growing file: finished after this long without growth")
        ->capture_default_str();
    sub_->add_option("--format", read_.format, "Stream format (auto: from its first bytes; evt2/evt3 for headerless RAW)")
        ->capture_default_str();
    sub_->add_option("--size", size_, "Sensor size WxH (headerless RAW and CSV streams)");
  }

  int Run() override {
    live::LiveOptions o;
    o.input = url_;
    o.read = read_;
    if (!size_.empty()) {
      int w = 0, h = 0;
      char x = 0;
      std::istringstream in(size_);
      if (!(in >> w >> x >> h) || x != 'x' || w <= 0 || h <= 0)
        return Fail(Status::InvalidArgument("--size '" + size_ + "' is not WIDTHxHEIGHT"));
      o.read.width = w;
      o.read.height = h;
    }
    o.reconnect = reconnect_;
    o.cache = false;
    o.idle_finish_s = idle_s_;
    auto src = live::LiveSource::Start(o);
    if (!src.ok()) return Fail(src.status());
    SignalScope signals;
    const auto start = std::chrono::steady_clock::now();
    bool had_error = false;
    const auto drain = [&] {
      for (const auto& m : (*src)->take_messages()) {
        ctx_.err << (m.error ? "warning: " : "") << m.text << "\n";
        had_error = had_error || m.error;
      }
    };
    while (!g_stop && !(*src)->wait_done(50)) {
      drain();
      if (duration_s_ > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= duration_s_)
        break;
    }
    (*src)->stop();
    const live::LiveStatus st = (*src)->status();
    src->get()->wait_done(5000);
    drain();
    const live::LiveStatus fin = (*src)->status();
    if (!fin.ready && fin.info.event_count == 0) {
      return Fail(Status::Failure(url_ + ": nothing was received (" + live::LiveStateName(st.state) + ")"));
    }
    const auto w = live::WriteReceived(**src, out_, encoding_);
    if (!w.ok()) return Fail(w.status());
    ctx_.out << "recorded " << fin.info.event_count << " events";
    if (fin.info.event_count)
      ctx_.out << " (t " << fin.info.t_first_us << " .. " << fin.info.t_last_us << " us)";
    ctx_.out << " from " << url_ << " to " << out_;
    if (!fin.gaps.empty()) ctx_.out << "; " << fin.gaps.size() << " gap(s) after drops";
    ctx_.out << "\n";
    // A stream that broke or sent garbage: what came is written, and the exit says so.
    return had_error && fin.state == live::LiveState::kFailed ? kExitBadInput : kExitOk;
  }

 private:
  std::string url_, out_, size_, encoding_ = "evt2";
  double duration_s_ = 0, idle_s_ = 2;
  bool reconnect_ = false;
  io::ReadOptions read_;
};

}  // namespace

std::unique_ptr<Command> MakeServeCommand(CommandContext ctx) { return std::make_unique<ServeCommand>(ctx); }
std::unique_ptr<Command> MakeRecordCommand(CommandContext ctx) { return std::make_unique<RecordCommand>(ctx); }

}  // namespace saccade::cli
