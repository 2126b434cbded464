// saccade-cli demo SCENARIO -o DIR [--seed N] [--duration-s S] [--option key=value ...]
// saccade-cli demo --list
#include <chrono>
#include <csignal>
#include <iomanip>
#include <unistd.h>

#include "app/cli/commands.h"
#include "engine/io/native_cache.h"
#include "engine/io/open.h"
#include "engine/sim/scenario.h"

namespace saccade::cli {

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) { g_interrupted = 1; }

class DemoCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("demo", "Generate a synthetic sequence with ground truth (deterministic from --seed)");
    sub_->add_option("SCENARIO", scenario_, "forward-collision, slider, calibration-rig, car-park, drone-obstacle");
    sub_->add_option("-o,--output", out_, "Folder to write the sequence into");
    sub_->add_option("--seed", seed_, "Random seed")->capture_default_str();
    sub_->add_option("--duration-s", duration_s_, "Length of the sequence in seconds (default: the scenario's)");
    sub_->add_option("--option", options_, "Scenario option key=value (repeatable); see --list");
    sub_->add_flag("--list", list_, "List the scenarios and their options");
  }

  int Run() override {
    if (list_) return List();
    if (scenario_.empty() || out_.empty()) return Fail(Status::InvalidArgument("give SCENARIO and -o DIR (or --list)"));
    const sim::Scenario* s = sim::FindScenario(scenario_);
    if (!s) return Fail(Status::InvalidArgument("no scenario '" + scenario_ + "'; see saccade-cli demo --list"));
    sim::ScenarioParams p;
    p.seed = seed_;
    p.duration_s = duration_s_;
    for (const auto& kv : options_) {
      const size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        return Fail(Status::InvalidArgument("--option '" + kv + "' must be key=value"));
      p.options[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    const bool tty = ::isatty(2) != 0;
    std::signal(SIGINT, OnInterrupt);
    const auto start = std::chrono::steady_clock::now();
    Progress progress([&](double f, const std::string& stage) {
      if (tty) {
        char line[96];
        std::snprintf(line, sizeof(line), "\r%-24s %5.1f%%", stage.c_str(), 100 * f);
        ctx_.err << line << std::flush;
      }
      return g_interrupted == 0;
    });
    const Status st = sim::Generate(*s, p, out_, progress);
    if (tty) ctx_.err << "\r" << std::string(40, ' ') << "\r" << std::flush;
    std::signal(SIGINT, SIG_DFL);
    if (!st.ok()) return Fail(st);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The events this process has just written and hashed: the header's facts,
    // without reading the file back (it went to the disk past the page cache).
    auto rec = io::MapCache(out_ + "/" + sim::kEventsFile, nullptr, io::BodyCheck::kNone);
    if (!rec.ok()) return Fail(rec.status());
    ctx_.out << "wrote " << out_ << "/session.saccade: " << (*rec)->info.event_count << " events ("
             << (*rec)->info.width << "x" << (*rec)->info.height << ", "
             << (*rec)->info.metadata["renders"] << " renders) in " << std::fixed << std::setprecision(1) << secs
             << " s\n";
    return kExitOk;
  }

 private:
  int List() {
    for (const auto& s : sim::Scenarios()) {
      ctx_.out << s->name() << "  (" << (s->default_duration_s() > 0 ? std::to_string(s->default_duration_s()).substr(0, 4) + " s" : std::string("length from its options")) << ")\n    " << s->description() << "\n";
      for (const auto& o : s->options())
        ctx_.out << "    --option " << o.key << "=" << o.default_value << "   " << o.help << "\n";
    }
    ctx_.out << "every scenario also takes:\n";
    for (const auto& o : sim::CommonScenarioOptions())
      ctx_.out << "    --option " << o.key << "=" << o.default_value << "   " << o.help << "\n";
    return kExitOk;
  }

  std::string scenario_, out_;
  unsigned seed_ = 1;
  double duration_s_ = 0;
  std::vector<std::string> options_;
  bool list_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeDemoCommand(CommandContext ctx) { return std::make_unique<DemoCommand>(ctx); }

}  // namespace saccade::cli
