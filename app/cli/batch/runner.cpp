#include "app/cli/batch/runner.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "engine/core/process.h"
#include "app/cli/batch/status.h"
#include "app/cli/cli_app.h"
#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"

namespace saccade::cli::batch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
void OnStopSignal(int sig) { g_stop_signal = sig; }

// SIGINT, SIGTERM and SIGHUP set g_stop_signal and interrupt blocking calls.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: waitpid returns EINTR
    for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &sa, &old_[s]);
  }
  ~StopSignals() {
    for (auto& [s, old] : old_) sigaction(s, &old, nullptr);
  }

 private:
  std::map<int, struct sigaction> old_;
};

std::string SlurmTaskId() {
  const char* job = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (job && task) return std::string(job) + "_" + task;
  const char* id = std::getenv("SLURM_JOB_ID");
  return id ? id : "";
}

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The last non-blank line of a log: the command's own message on failure.
std::string LastLine(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line)) {
    // A terminal progress line is rewritten in place; keep what follows the last '\r'.
    if (auto p = line.rfind('\r'); p != std::string::npos) line = line.substr(p + 1);
    if (line.find_first_not_of(" \t") != std::string::npos) last = line;
  }
  return last;
}

std::string SignalName(int sig) {
  const char* d = strsignal(sig);
  return "signal " + std::to_string(sig) + (d ? std::string(" (") + d + ")" : std::string());
}

std::string Clock(double s) {
  const long t = std::lround(std::max(0.0, s));
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

}  // namespace

int RunOne(const Plan& plan, size_t i, std::ostream& err) {
  const PlannedTask& t = plan.tasks[i];
  const std::string dir = plan.TaskDir(i);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    err << "saccade-cli batch: cannot create " << dir << ": " << ec.message() << "\n";
    return kExitFailure;
  }
  // A previous attempt's records (and its COCO boxes, which a detect run without ground truth does not rewrite).
  for (const char* stale : {"status.json", "result.json", "log.txt", "stdout.txt", "started.json", "coco.json"})
    fs::remove(dir + "/" + stale, ec);

  TaskStatus s;
  s.host = HostName();
  s.slurm_job = SlurmTaskId();
  s.argv = t.argv;
  if (!t.error.empty()) {
    s.state = "failed";
    s.exit_code = t.error_exit ? t.error_exit : kExitBadInput;
    s.reason = t.error;
    s.finished_utc = UtcNow();
    std::ofstream(dir + "/log.txt") << t.error << "\n";
    const Status st = WriteTaskStatus(dir, s);
    if (!st.ok()) err << "saccade-cli batch: " << st.message() << "\n";
    return s.exit_code;
  }

  const json started = {{"host", s.host}, {"pid", static_cast<int64_t>(getpid())}, {"started_utc", UtcNow()},
                        {"slurm_job", s.slurm_job}};
  if (Status st = WriteFileAtomically(dir + "/started.json", DumpJson(started, 2) + "\n"); !st.ok()) {
    err << "saccade-cli batch: " << st.message() << "\n";
    return kExitFailure;
  }
  std::vector<std::string> argv = {CliExecutable()};
  argv.insert(argv.end(), t.argv.begin(), t.argv.end());
  const std::string out_tmp = dir + "/.stdout.tmp", log_tmp = dir + "/.log.tmp";

  const StopSignals signals;
  const auto t0 = std::chrono::steady_clock::now();
  auto pid = Spawn(argv, out_tmp, log_tmp);
  ExitStatus e;
  if (pid.ok()) {
    bool forwarded = false;  // a stop request reaches the task's process once
    e = Wait(*pid, [&] {
      if (g_stop_signal && !forwarded) kill(*pid, SIGTERM), forwarded = true;
    });
  }
  s.runtime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.finished_utc = UtcNow();

  const std::string out = Slurp(out_tmp), log = Slurp(log_tmp);
  fs::rename(log_tmp, dir + "/log.txt", ec);
  bool result_ok = false;
  std::string why;
  if (IsJsonTask(plan.task)) {
    const json j = json::parse(out, nullptr, false);
    result_ok = !j.is_discarded() && j.is_object();
    if (result_ok) fs::rename(out_tmp, dir + "/result.json", ec);
    else fs::rename(out_tmp, dir + "/stdout.txt", ec), why = "the command printed no JSON summary";
  } else {
    // convert and render: the file written, and its size.
    const auto bytes = fs::file_size(t.output, ec);
    if (ec) {
      why = "no output file " + t.output;
    } else {
      const json r = {{"output", t.output}, {"bytes", static_cast<int64_t>(bytes)}};
      const Status st = WriteFileAtomically(dir + "/result.json", DumpJson(r, 2) + "\n");
      result_ok = st.ok();
      if (!st.ok()) why = st.message();
    }
    fs::rename(out_tmp, dir + "/stdout.txt", ec);
  }

  s.exit_code = pid.ok() ? e.code : kExitFailure;
  s.signal = e.signal;
  if (!pid.ok()) {
    s.reason = pid.status().message();
  } else if (g_stop_signal) {
    s.reason = "stopped by " + SignalName(g_stop_signal);
    if (s.exit_code == 0) s.exit_code = 128 + g_stop_signal;
  } else if (e.signal) {
    s.reason = "crashed: " + SignalName(e.signal);
  } else if (e.code != 0) {
    s.reason = LastLine(log);
    if (s.reason.empty()) s.reason = "exit code " + std::to_string(e.code);
  } else if (!result_ok) {
    s.reason = why;
    s.exit_code = kExitFailure;
  }
  s.state = s.exit_code == 0 ? "done" : "failed";
  if (Status st = WriteTaskStatus(dir, s); !st.ok()) {
    err << "saccade-cli batch: " << st.message() << "\n";
    return kExitFailure;
  }
  fs::remove(dir + "/started.json", ec);
  return s.exit_code;
}

int RunLocal(const Plan& plan, const LocalRunOptions& o, std::ostream& out, std::ostream& err) {
  int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<size_t> to_run;
  size_t skipped = 0;
  for (size_t i = 0; i < plan.tasks.size(); ++i) {
    if (!o.force && TaskDone(plan, i)) ++skipped;
    else to_run.push_back(i);
  }
  const bool tty = isatty(STDERR_FILENO) && &err == &std::cerr;
  const std::string label = "batch " + plan.task;
  if (skipped) out << label << ": " << skipped << " of " << plan.tasks.size() << " tasks already done (--force redoes them)\n";
  if (to_run.empty()) {
    out << label << ": nothing to do\n";
    return kExitOk;
  }

  const StopSignals signals;
  std::map<pid_t, size_t> running;
  size_t next = 0, finished = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const auto progress = [&] {
    if (!tty) return;
    std::string eta = "";
    if (finished > 0) eta = ", ETA " + Clock(elapsed() / static_cast<double>(finished) * static_cast<double>(to_run.size() - finished));
    err << "\r\033[K" << label << ": " << finished << "/" << to_run.size() << " finished (" << failed << " failed), "
        << running.size() << " running, " << Clock(elapsed()) << " elapsed" << eta << std::flush;
  };
  const std::string self = CliExecutable();
  while ((next < to_run.size() || !running.empty())) {
    while (!g_stop_signal && next < to_run.size() && static_cast<int>(running.size()) < jobs) {
      const size_t i = to_run[next++];
      auto pid = Spawn({self, "batch", "run-one", plan.results, "--index", std::to_string(i)}, "/dev/null", "/dev/null");
      if (!pid.ok()) {
        err << "\n" << label << ": " << pid.status().message() << "\n";
        ++finished, ++failed;
        continue;
      }
      running[*pid] = i;
    }
    progress();
    if (running.empty()) break;
    int status = 0;
    const pid_t r = waitpid(-1, &status, 0);
    if (r < 0) {
      if (errno == EINTR && g_stop_signal) {
        for (const auto& [pid, i] : running) kill(pid, SIGTERM);
      } else if (errno != EINTR) {
        break;
      }
      continue;
    }
    auto it = running.find(r);
    if (it == running.end()) continue;
    const size_t i = it->second;
    running.erase(it);
    ++finished;
    const auto st = ReadTaskStatus(plan.TaskDir(i));
    const bool ok = st && st->state == "done";
    if (!ok) ++failed;
    if (!tty) {
      out << label << ": [" << finished << "/" << to_run.size() << "] " << plan.tasks[i].name << " "
          << (ok ? "done" : "failed");
      if (st) out << " (" << Clock(st->runtime_s) << ")";
      if (!ok) out << ": " << (st ? st->reason : std::string("no record written"));
      out << "\n" << std::flush;
    }
  }
  if (tty) err << "\r\033[K" << std::flush;
  if (g_stop_signal) {
    err << label << ": interrupted after " << finished << " of " << to_run.size()
        << " tasks; run the same command again to finish the rest\n";
    return 130;
  }
  const BatchView v = ViewBatch(plan, false);
  out << label << ": " << plan.tasks.size() << " tasks, " << v.Count("done") << " done, " << v.Count("failed")
      << " failed, " << Clock(elapsed()) << " with " << jobs << " worker" << (jobs == 1 ? "" : "s") << "\n";
  for (size_t i = 0; i < plan.tasks.size(); ++i)
    if (v.tasks[i].state == "failed")
      out << "  failed " << plan.tasks[i].name << " (exit " << v.tasks[i].exit_code << "): " << v.tasks[i].reason << "\n";
  return v.Count("done") == plan.tasks.size() ? kExitOk : kExitFailure;
}

}  // namespace saccade::cli::batch
