#include "app/cli/batch/status.h"

#include <signal.h>

#include <filesystem>

#include "engine/core/json_file.h"
#include "engine/core/process.h"

namespace saccade::cli::batch {

namespace {

// A local run-one that began on this host and whose process still lives.
bool RunningHere(const std::string& dir) {
  auto j = ReadJsonFile(dir + "/started.json");
  if (!j.ok()) return false;
  const int64_t pid = JsonValueOr<int64_t>(*j, "pid", 0);
  return JsonValueOr<std::string>(*j, "host", "") == HostName() && pid > 0 && kill(static_cast<pid_t>(pid), 0) == 0;
}

}  // namespace

size_t BatchView::Count(const std::string& state) const {
  size_t n = 0;
  for (const auto& t : tasks) n += t.state == state;
  return n;
}

BatchView ViewBatch(const Plan& plan, bool ask_slurm) {
  BatchView v;
  v.submissions = ReadSubmissions(plan.results);
  SlurmView slurm;
  if (ask_slurm && !v.submissions.empty()) slurm = AskSlurm(v.submissions);
  v.slurm_note = slurm.note;
  for (size_t i = 0; i < plan.tasks.size(); ++i) {
    TaskView t;
    const std::string dir = plan.TaskDir(i);
    const auto s = ReadTaskStatus(dir);
    const Submission* last = nullptr;
    for (const auto& sub : v.submissions)
      for (size_t k : sub.indices)
        if (k == i) last = &sub;
    if (last) t.slurm_job = last->job_id + "_" + std::to_string(i);
    const auto queued = slurm.queued.find(i);
    if (queued != slurm.queued.end()) {
      t.state = queued->second == "RUNNING" || queued->second == "COMPLETING" ? "running" : "queued";
      t.reason = "Slurm: " + queued->second;
    } else if (s && s->argv == plan.tasks[i].argv) {
      t.state = s->state == "done" ? "done" : "failed";
      t.reason = s->reason;
      t.exit_code = s->exit_code;
      t.runtime_s = s->runtime_s;
      if (!s->slurm_job.empty()) t.slurm_job = s->slurm_job;
    } else if (TaskStarted(dir) && RunningHere(dir)) {
      t.state = "running";
    } else if (last && ask_slurm) {
      // Submitted, no longer queued, and no record: Slurm ended it before run-one could write one.
      t.state = "failed";
      const auto fin = slurm.finished.find(i);
      t.reason = "the Slurm task " + t.slurm_job + " ended without a result" +
                 (fin != slurm.finished.end() ? " (" + fin->second + ")" : std::string(" (cancelled, timed out, out of memory or its node failed)")) +
                 "; see " + plan.results + "/slurm/" + last->job_id + "_" + std::to_string(i) + ".out";
      t.exit_code = -1;
    } else if (TaskStarted(dir)) {
      t.state = "failed";
      t.reason = "started but never finished (its process was killed)";
      t.exit_code = -1;
    } else {
      t.state = "pending";
    }
    v.tasks.push_back(std::move(t));
  }
  return v;
}

}  // namespace saccade::cli::batch
