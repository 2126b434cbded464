#include "app/cli/batch/slurm.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/core/process.h"
#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"

namespace saccade::cli::batch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Single-quoted for bash.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Tool(const char* env, const char* name) {
  const char* e = std::getenv(env);
  return e && *e ? e : name;
}

// Lines "JOBID_TASK|STATE" or "JOBID_[0-5%2]|STATE" into index -> state for `job`.
void ParseStates(const std::string& text, const std::string& job, std::map<size_t, std::string>* out) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto bar = line.find('|');
    if (bar == std::string::npos) continue;
    const std::string id = line.substr(0, bar);
    std::string state = line.substr(bar + 1);
    if (auto sp = state.find_first_of(" |"); sp != std::string::npos) state.resize(sp);
    if (id.rfind(job + "_", 0) != 0) continue;
    std::string rest = id.substr(job.size() + 1);
    if (rest.find('.') != std::string::npos) continue;  // a step (.batch, .0), not the task
    if (!rest.empty() && rest.front() == '[') rest = rest.substr(1, rest.find(']') - 1);
    for (size_t i : ParseArraySpec(rest)) (*out)[i] = state;
  }
}

}  // namespace

std::string ArraySpec(const std::vector<size_t>& indices, int array_max) {
  std::vector<size_t> v = indices;
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  std::string s;
  for (size_t a = 0; a < v.size();) {
    size_t b = a;
    while (b + 1 < v.size() && v[b + 1] == v[b] + 1) ++b;
    if (!s.empty()) s += ",";
    s += std::to_string(v[a]);
    if (b > a) s += "-" + std::to_string(v[b]);
    a = b + 1;
  }
  if (array_max > 0) s += "%" + std::to_string(array_max);
  return s;
}

std::vector<size_t> ParseArraySpec(const std::string& spec) {
  std::vector<size_t> out;
  std::string body = spec.substr(0, spec.find('%'));
  std::stringstream ss(body);
  std::string part;
  while (std::getline(ss, part, ',')) {
    try {
      const auto dash = part.find('-');
      const size_t a = std::stoul(part.substr(0, dash));
      const size_t b = dash == std::string::npos ? a : std::stoul(part.substr(dash + 1));
      for (size_t i = a; i <= b; ++i) out.push_back(i);
    } catch (const std::exception&) {
    }
  }
  return out;
}

std::string DefaultMemory(const Plan& plan, const std::vector<size_t>& indices) {
  int64_t largest = 0;
  for (size_t i : indices) largest = std::max(largest, plan.tasks[i].input_bytes);
  const int64_t mib = std::max<int64_t>(1024, 256 + 4 * largest / (1 << 20));
  return std::to_string((mib + 255) / 256 * 256) + "M";
}

std::string SbatchScript(const Plan& plan, const std::vector<size_t>& indices, const SlurmOptions& o,
                         const std::string& cli) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Saccade batch: " << plan.Describe() << ", " << indices.size() << " of " << plan.tasks.size()
    << " sequences of " << plan.manifest << "\n"
    << "#SBATCH --job-name=saccade-" << plan.task << "\n"
    << "#SBATCH --array=" << ArraySpec(indices, o.array_max) << "\n"
    << "#SBATCH --output=" << plan.results << "/slurm/%A_%a.out\n"
    << "#SBATCH --cpus-per-task=" << (o.cpus_per_task > 0 ? o.cpus_per_task : 1) << "\n"
    << "#SBATCH --mem=" << (o.mem.empty() ? DefaultMemory(plan, indices) : o.mem) << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.account.empty()) s << "#SBATCH --account=" << o.account << "\n";
  s << "#SBATCH --requeue\n"
    << "# One sequence per array task; its record goes to " << plan.results << "/tasks/NAME/.\n"
    << "exec " << Quote(cli) << " batch run-one " << Quote(plan.results) << " --index \"$SLURM_ARRAY_TASK_ID\"\n";
  return s.str();
}

std::vector<Submission> ReadSubmissions(const std::string& results) {
  std::vector<Submission> out;
  std::error_code ec;
  if (!fs::exists(results + "/slurm.json", ec)) return out;
  auto j = ReadJsonFile(results + "/slurm.json");
  if (!j.ok() || !j->contains("submissions")) return out;
  const auto list = (*j)["submissions"];
  if (!list.is_array()) return out;
  for (const auto& x : list) {
    Submission s;
    s.job_id = JsonValueOr<std::string>(x, "job_id", "");
    s.script = JsonValueOr<std::string>(x, "script", "");
    s.submitted_utc = JsonValueOr<std::string>(x, "submitted_utc", "");
    s.indices = JsonValueOr<std::vector<size_t>>(x, "indices", {});
    if (!s.job_id.empty()) out.push_back(std::move(s));
  }
  return out;
}

Result<Submission> Submit(const Plan& plan, const std::vector<size_t>& indices, const SlurmOptions& o) {
  std::vector<Submission> all = ReadSubmissions(plan.results);
  std::error_code ec;
  fs::create_directories(plan.results + "/slurm", ec);
  if (ec) return Status::IoError("cannot create " + plan.results + "/slurm: " + ec.message());
  Submission sub;
  sub.indices = indices;
  sub.script = plan.results + "/slurm/submit-" + std::to_string(all.size() + 1) + ".sbatch";
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically(sub.script, SbatchScript(plan, indices, o, CliExecutable())));
  fs::permissions(sub.script, fs::perms::owner_exec, fs::perm_options::add, ec);
  auto r = RunCapture({Tool("SACCADE_SBATCH", "sbatch"), "--parsable", sub.script});
  if (!r.ok()) return Status::Failure(r.status().message() + " (is Slurm installed, and sbatch on PATH?)");
  if (r->exit_code != 0) {
    std::string msg = r->err.empty() ? r->out : r->err;
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    return Status::Failure("sbatch refused " + sub.script + " (exit " + std::to_string(r->exit_code) + "): " + msg);
  }
  std::string id = r->out.substr(0, r->out.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    return Status::Failure("sbatch printed no job id: '" + r->out + "'");
  sub.job_id = id;
  sub.submitted_utc = UtcNow();
  all.push_back(sub);
  json list = json::array();
  for (const auto& s : all)
    list.push_back({{"job_id", s.job_id}, {"script", s.script}, {"submitted_utc", s.submitted_utc}, {"indices", s.indices}});
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically(plan.results + "/slurm.json", DumpJson(json{{"submissions", list}}, 2) + "\n"));
  return sub;
}

SlurmView AskSlurm(const std::vector<Submission>& submissions) {
  SlurmView v;
  if (submissions.empty()) return v;
  std::string ids;
  for (const auto& s : submissions) ids += (ids.empty() ? "" : ",") + s.job_id;
  // Later submissions win: a resubmitted task's state is its latest run's.
  auto q = RunCapture({Tool("SACCADE_SQUEUE", "squeue"), "-h", "-r", "-j", ids, "-o", "%i|%T"});
  if (q.ok() && q->exit_code == 0) {
    for (const auto& s : submissions) ParseStates(q->out, s.job_id, &v.queued);
  } else {
    // squeue fails for job ids the controller has forgotten: ask job by job.
    for (const auto& s : submissions) {
      auto one = RunCapture({Tool("SACCADE_SQUEUE", "squeue"), "-h", "-r", "-j", s.job_id, "-o", "%i|%T"});
      if (one.ok() && one->exit_code == 0) ParseStates(one->out, s.job_id, &v.queued);
      else if (!one.ok()) v.note = "squeue: " + one.status().message();
    }
  }
  auto a = RunCapture({Tool("SACCADE_SACCT", "sacct"), "-n", "-P", "-X", "-j", ids, "-o", "JobID,State"});
  if (a.ok() && a->exit_code == 0) {
    for (const auto& s : submissions) ParseStates(a->out, s.job_id, &v.finished);
  } else {
    std::string msg = a.ok() ? (a->err.empty() ? a->out : a->err) : a.status().message();
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    if (v.note.empty()) v.note = "sacct: " + msg;
  }
  return v;
}

}  // namespace saccade::cli::batch
