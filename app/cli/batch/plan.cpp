#include "app/cli/batch/plan.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "app/cli/cli_app.h"
#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"

namespace saccade::cli::batch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool Has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// The file convert and render write ("" for the other tasks).
std::string OutputFile(const std::string& task, const ManifestEntry& e, const std::string& output_ext,
                       const std::string& dir) {
  if (task == "convert") return dir + "/" + e.name + "." + output_ext;
  if (task == "render") return dir + "/render.png";
  return "";
}

// The full command of one sequence's task.
std::vector<std::string> TaskArgv(const std::string& task, const ManifestEntry& e, const std::vector<std::string>& args,
                                  const std::vector<std::string>& overrides, const std::string& output_ext,
                                  const std::string& dir) {
  std::vector<std::string> a;
  const auto append = [&](const std::vector<std::string>& more) { a.insert(a.end(), more.begin(), more.end()); };
  if (task == "ttc") {
    a = {"ttc", e.path};
  } else if (task == "detect") {
    a = {"detect", e.path, "--coco-data", dir + "/coco.json"};
  } else if (task == "eval-coco") {
    a = {"eval", "coco", "--coco-data", dir + "/coco.json"};
    if (!Has(overrides, "--dt")) append({"--dt", e.path});
  } else if (task == "calibrate-event-rgb") {
    a = {"calibrate", "event-rgb", EndsWith(e.path, ".saccade") ? "--session" : "--events", e.path, "-o",
         dir + "/rig.json"};
  } else if (task == "convert") {
    a = {"convert", e.path, OutputFile(task, e, output_ext, dir)};
  } else if (task == "render") {
    a = {"render", e.path, "-o", OutputFile(task, e, output_ext, dir)};
  }
  append(args);
  append(overrides);
  if (IsJsonTask(task)) a.push_back("--json");
  return a;
}

// CLI11's complaint about argv, or "" when it parses.
std::string ParseError(const std::vector<std::string>& argv) {
  std::vector<std::string> full = {"saccade-cli"};
  full.insert(full.end(), argv.begin(), argv.end());
  std::ostringstream err;
  if (CheckCliArgs(full, err) == kExitOk) return "";
  std::string m = err.str();
  const std::string hint = "Run 'saccade-cli --help' for usage.\n";
  if (auto p = m.find(hint); p != std::string::npos) m.erase(p, hint.size());
  if (m.rfind("saccade-cli: ", 0) == 0) m.erase(0, 13);
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  return m;
}

int64_t InputBytes(const std::string& path) {
  std::error_code ec;
  if (!EndsWith(path, ".saccade")) {
    const auto n = fs::file_size(path, ec);
    return ec ? 0 : static_cast<int64_t>(n);
  }
  int64_t total = 0;
  for (fs::recursive_directory_iterator it(fs::path(path).parent_path(), ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) total += static_cast<int64_t>(it->file_size(ec));
  return total;
}

json StringsJson(const std::vector<std::string>& v) { return json(v); }

std::vector<std::string> Strings(const json& j, const char* key) {
  std::vector<std::string> v;
  if (j.contains(key) && j[key].is_array())
    for (const auto& x : j[key]) v.push_back(x.is_string() ? x.get<std::string>() : x.dump());
  return v;
}

}  // namespace

const std::vector<std::string>& TaskNames() {
  static const std::vector<std::string> n = {"ttc", "detect", "eval-coco", "calibrate-event-rgb", "convert", "render"};
  return n;
}

bool IsJsonTask(const std::string& task) { return task != "convert" && task != "render"; }

std::string Plan::Describe() const {
  std::string s = task;
  for (const auto& a : args) s += " " + a;
  return s;
}

Result<Plan> MakePlan(const Manifest& manifest, const std::string& task, const std::vector<std::string>& args,
                      const std::string& output_ext, const std::string& results) {
  if (!Has(TaskNames(), task)) {
    std::string known;
    for (const auto& n : TaskNames()) known += (known.empty() ? "" : ", ") + n;
    return Status::InvalidArgument("--task '" + task + "' is not one of " + known);
  }
  if (task == "convert" && output_ext.empty())
    return Status::InvalidArgument("--task convert needs --output-ext (csv, txt, h5 or raw)");
  Plan p;
  p.task = task;
  p.args = args;
  p.output_ext = output_ext;
  p.manifest = manifest.source;
  p.results = fs::absolute(results).lexically_normal().string();
  while (p.results.size() > 1 && p.results.back() == '/') p.results.pop_back();
  bool any_ok = false;
  std::string first_error;
  for (const ManifestEntry& e : manifest.entries) {
    PlannedTask t;
    t.name = e.name;
    t.input = e.path;
    const std::string dir = p.results + "/tasks/" + e.name;
    t.argv = TaskArgv(task, e, args, e.args, output_ext, dir);
    t.output = OutputFile(task, e, output_ext, dir);
    t.error = e.error;
    t.error_exit = t.error.empty() ? 0 : kExitBadInput;
    if (t.error.empty()) {
      const std::string why = ParseError(t.argv);
      if (!why.empty()) {
        t.error = e.where + ": " + why;
        t.error_exit = kExitUsage;
        if (first_error.empty()) first_error = why;
      } else {
        any_ok = true;
      }
    }
    t.input_bytes = t.error.empty() ? InputBytes(e.path) : 0;
    p.tasks.push_back(std::move(t));
  }
  // The task's options alone (without any entry's overrides) failing for every
  // sequence is a typo in the batch's options, reported before anything runs.
  if (!any_ok && !first_error.empty()) {
    const std::string common = ParseError(TaskArgv(task, manifest.entries.front(), args, {}, output_ext, "/tmp"));
    if (!common.empty()) return Status::InvalidArgument("the options of " + p.Describe() + ": " + common);
  }
  return p;
}

json PlanJson(const Plan& p) {
  json tasks = json::array();
  for (const auto& t : p.tasks)
    tasks.push_back({{"name", t.name}, {"input", t.input}, {"argv", StringsJson(t.argv)}, {"output", t.output}, {"error", t.error},
                     {"error_exit", t.error_exit}, {"input_bytes", t.input_bytes}});
  return {{"format", "saccade-batch"}, {"version", 1},       {"task", p.task},
          {"args", StringsJson(p.args)}, {"output_ext", p.output_ext}, {"manifest", p.manifest},
          {"results", p.results},       {"tasks", tasks}};
}

Status WritePlan(const Plan& p) {
  std::error_code ec;
  fs::create_directories(p.results + "/tasks", ec);
  if (ec) return Status::IoError("cannot create " + p.results + "/tasks: " + ec.message());
  return WriteFileAtomically(p.results + "/batch.json", DumpJson(PlanJson(p), 2) + "\n");
}

Result<Plan> ReadPlan(const std::string& results) {
  const std::string path = results + "/batch.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) return Status::NotFound(results + " holds no batch (no batch.json)");
  auto j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  try {
    if (j->value("format", "") != "saccade-batch") return Status::BadInput(path + ": not a Saccade batch plan");
    Plan p;
    p.task = (*j)["task"].get<std::string>();
    p.args = Strings(*j, "args");
    p.output_ext = j->value("output_ext", "");
    p.manifest = j->value("manifest", "");
    // The folder as found now: a results folder may be moved or mounted elsewhere.
    p.results = fs::absolute(results).lexically_normal().string();
    while (p.results.size() > 1 && p.results.back() == '/') p.results.pop_back();
    for (const auto& t : (*j)["tasks"]) {
      PlannedTask x;
      x.name = t["name"].get<std::string>();
      x.input = t.value("input", "");
      x.argv = Strings(t, "argv");
      x.output = t.value("output", "");
      x.error = t.value("error", "");
      x.error_exit = t.value("error_exit", 0);
      x.input_bytes = t.value("input_bytes", int64_t{0});
      p.tasks.push_back(std::move(x));
    }
    return p;
  } catch (const json::exception& e) {
    return Status::BadInput(path + ": " + e.what());
  }
}

bool SamePlan(const Plan& a, const Plan& b) {
  if (a.task != b.task || a.args != b.args || a.output_ext != b.output_ext || a.tasks.size() != b.tasks.size())
    return false;
  for (size_t i = 0; i < a.tasks.size(); ++i)
    if (a.tasks[i].name != b.tasks[i].name || a.tasks[i].argv != b.tasks[i].argv || a.tasks[i].error != b.tasks[i].error)
      return false;
  return true;
}

std::optional<TaskStatus> ReadTaskStatus(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir + "/status.json", ec)) return std::nullopt;
  auto j = ReadJsonFile(dir + "/status.json");
  if (!j.ok()) return std::nullopt;  // torn or foreign: the task counts as not done
  TaskStatus s;
  s.state = JsonValueOr<std::string>(*j, "state", "");
  s.exit_code = JsonValueOr<int>(*j, "exit_code", 0);
  s.signal = JsonValueOr<int>(*j, "signal", 0);
  s.reason = JsonValueOr<std::string>(*j, "reason", "");
  s.runtime_s = JsonValueOr<double>(*j, "runtime_s", 0.0);
  s.host = JsonValueOr<std::string>(*j, "host", "");
  s.finished_utc = JsonValueOr<std::string>(*j, "finished_utc", "");
  s.slurm_job = JsonValueOr<std::string>(*j, "slurm_job", "");
  s.argv = Strings(*j, "argv");
  return s;
}

Status WriteTaskStatus(const std::string& dir, const TaskStatus& s) {
  json j = {{"state", s.state},       {"exit_code", s.exit_code}, {"signal", s.signal},
            {"reason", s.reason},     {"runtime_s", s.runtime_s}, {"host", s.host},
            {"finished_utc", s.finished_utc}, {"argv", StringsJson(s.argv)}};
  if (!s.slurm_job.empty()) j["slurm_job"] = s.slurm_job;
  return WriteFileAtomically(dir + "/status.json", DumpJson(j, 2) + "\n");
}

bool TaskStarted(const std::string& dir) {
  std::error_code ec;
  return fs::exists(dir + "/started.json", ec);
}

bool TaskDone(const Plan& plan, size_t i) {
  const auto s = ReadTaskStatus(plan.TaskDir(i));
  return s && s->state == "done" && s->argv == plan.tasks[i].argv;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string CliExecutable() {
  if (const char* e = std::getenv("SACCADE_CLI"); e && *e) return e;
  std::error_code ec;
  const auto self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("saccade-cli") : self.string();
}

}  // namespace saccade::cli::batch
