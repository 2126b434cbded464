// saccade-cli batch: one headless task over every sequence of a manifest, on
// this machine (run) or as a Slurm job array (submit); status, and one merged
// table (merge). Each task is the single command, run in its own process.
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "app/cli/batch/manifest.h"
#include "app/cli/batch/merge.h"
#include "app/cli/batch/plan.h"
#include "app/cli/batch/runner.h"
#include "app/cli/batch/slurm.h"
#include "app/cli/batch/status.h"
#include "app/cli/commands.h"
#include "engine/core/json_file.h"

namespace saccade::cli {

namespace {

using namespace batch;

std::string TaskList() {
  std::string s;
  for (const auto& n : TaskNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

class BatchCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("batch", "Run one task over every sequence of a dataset, here or on a Slurm cluster, "
                                       "and merge the results into one table");
    sub_->require_subcommand(1);
    const std::string task_help = "The task: " + TaskList() +
                                  ". Options this command does not know are the task's own (those of "
                                  "'saccade-cli ttc' etc.), the same for every sequence; put them after --";

    run_ = sub_->add_subcommand("run", "Run the tasks on this machine, one process per sequence");
    run_->add_option("MANIFEST", manifest_, "Folder of sequences, or a CSV / YAML list (path + overrides)")->required();
    AddPlanOptions(run_, task_help);
    run_->add_option("-j,--jobs", jobs_, "Tasks at a time (default: one per core)")->check(CLI::Range(1, 1024));

    one_ = sub_->add_subcommand("run-one", "Run one task of a planned batch (what each Slurm array task calls)");
    one_->add_option("RESULTS", results_, "The batch's results folder")->required();
    one_->add_option("--index", index_, "The task's index (default: $SLURM_ARRAY_TASK_ID)");

    status_ = sub_->add_subcommand("status", "Done, failed, running, queued and pending tasks");
    status_->add_option("RESULTS", results_, "The batch's results folder")->required();
    status_->add_flag("--json", json_, "Print the status as JSON");
    status_->add_flag("--no-slurm", no_slurm_, "Do not ask squeue / sacct");

    merge_ = sub_->add_subcommand("merge", "Write RESULTS/merged.csv, merged.md and merged.json");
    merge_->add_option("RESULTS", results_, "The batch's results folder")->required();

    submit_ = sub_->add_subcommand("submit", "Submit the unfinished tasks as a Slurm job array");
    submit_->add_option("MANIFEST", manifest_, "Folder of sequences, or a CSV / YAML list (not with --resume)");
    AddPlanOptions(submit_, task_help);
    submit_->add_flag("--slurm", slurm_, "Submit to Slurm with sbatch (the scheduler batch submit uses)")->required();
    submit_->add_flag("--resume", resume_, "Resubmit only the batch's failed or missing tasks (no MANIFEST, no --task)");
    submit_->add_flag("--dry-run", dry_run_, "Print the sbatch script and submit nothing");
    submit_->add_option("--partition", slurm_opt_.partition, "Slurm partition");
    submit_->add_option("--time", slurm_opt_.time, "Time limit per task (Slurm's format, e.g. 00:30:00)");
    submit_->add_option("--mem", slurm_opt_.mem, "Memory per task (e.g. 4G; default: from the largest sequence)");
    submit_->add_option("--account", slurm_opt_.account, "Slurm account to charge");
    submit_->add_option("--cpus-per-task", slurm_opt_.cpus_per_task, "Cores per task")->check(CLI::Range(1, 1024));
    submit_->add_option("--array-max", slurm_opt_.array_max, "Array tasks running at once (the %K throttle)")
        ->check(CLI::Range(1, 100000));
  }

  int Run() override {
    if (run_->parsed()) return RunLocalBatch();
    if (one_->parsed()) return RunOneTask();
    if (status_->parsed()) return ShowStatus();
    if (merge_->parsed()) return MergeBatch();
    return SubmitBatch();
  }

 private:
  void AddPlanOptions(CLI::App* c, const std::string& task_help) {
    c->add_option("--task", task_, task_help);
    c->add_option("-o,--results", results_, "Results folder (on a shared filesystem for Slurm)")->required();
    c->add_option("--output-ext", output_ext_, "convert: extension of the converted files (csv, txt, h5, raw)");
    c->add_flag("--force", force_, "Redo finished tasks; replace a results folder holding another batch");
    c->allow_extras();
    c->fallthrough(false);  // the task's options stay with this command
  }

  // The task's options: what the batch command did not take.
  std::vector<std::string> TaskArgs(CLI::App* c) const {
    std::vector<std::string> a = c->remaining();
    a.insert(a.end(), ctx_.after_dashes.begin(), ctx_.after_dashes.end());
    return a;
  }

  // Plans the batch from the manifest, checking every command once, and records
  // the plan (refusing a results folder that holds a different batch).
  Result<Plan> Prepare(CLI::App* c, bool write) {
    if (task_.empty()) return Status::InvalidArgument("--task is required (" + TaskList() + ")");
    auto m = ReadManifest(manifest_);
    if (!m.ok()) return m.status();
    auto plan = MakePlan(*m, task_, TaskArgs(c), output_ext_, results_);
    if (!plan.ok()) return plan.status();
    auto old = ReadPlan(results_);
    if (old.ok() && (old->task != plan->task || old->args != plan->args || old->output_ext != plan->output_ext) && !force_)
      return Status::Conflict(results_ + " holds the batch '" + old->Describe() + "' (of " + old->manifest +
                              "); write this one to another folder, or --force to replace it");
    if (write) SACCADE_RETURN_IF_ERROR(WritePlan(*plan));
    size_t bad = 0;
    for (const auto& t : plan->tasks) bad += !t.error.empty();
    if (bad) ctx_.err << "saccade-cli batch: " << bad << " of " << plan->tasks.size()
                      << " sequences cannot run and will be recorded as failed (see batch status)\n";
    return plan;
  }

  int RunLocalBatch() {
    auto plan = Prepare(run_, true);
    if (!plan.ok()) return Fail(plan.status());
    return RunLocal(*plan, {jobs_, force_}, ctx_.out, ctx_.err);
  }

  int RunOneTask() {
    auto plan = ReadPlan(results_);
    if (!plan.ok()) return Fail(plan.status());
    int64_t i = index_;
    if (i < 0) {
      const char* env = std::getenv("SLURM_ARRAY_TASK_ID");
      if (!env) return Fail(Status::InvalidArgument("no --index and no $SLURM_ARRAY_TASK_ID"));
      i = std::atoll(env);
    }
    if (i < 0 || static_cast<size_t>(i) >= plan->tasks.size())
      return Fail(Status::InvalidArgument("--index " + std::to_string(i) + " is outside the batch's " +
                                          std::to_string(plan->tasks.size()) + " tasks"));
    return RunOne(*plan, static_cast<size_t>(i), ctx_.err);
  }

  int ShowStatus() {
    auto plan = ReadPlan(results_);
    if (!plan.ok()) return Fail(plan.status());
    const BatchView v = ViewBatch(*plan, !no_slurm_);
    if (json_) {
      nlohmann::json tasks = nlohmann::json::array();
      for (size_t i = 0; i < plan->tasks.size(); ++i) {
        const auto& t = v.tasks[i];
        nlohmann::json j = {{"index", i}, {"sequence", plan->tasks[i].name}, {"state", t.state}};
        if (t.state == "done" || t.state == "failed") j["exit_code"] = t.exit_code, j["runtime_s"] = t.runtime_s;
        if (!t.reason.empty()) j["reason"] = t.reason;
        if (!t.slurm_job.empty()) j["slurm_job"] = t.slurm_job;
        tasks.push_back(j);
      }
      nlohmann::json counts;
      for (const char* s : {"done", "failed", "running", "queued", "pending"}) counts[s] = v.Count(s);
      nlohmann::json j = {{"task", plan->Describe()}, {"tasks", tasks}, {"counts", counts}};
      if (!v.slurm_note.empty()) j["slurm_note"] = v.slurm_note;
      nlohmann::json jobs = nlohmann::json::array();
      for (const auto& s : v.submissions) jobs.push_back(s.job_id);
      j["slurm_jobs"] = jobs;
      ctx_.out << DumpJson(j, 2) << "\n";
      return kExitOk;
    }
    ctx_.out << "batch " << plan->Describe() << " (" << plan->tasks.size() << " sequences)\n";
    for (size_t i = 0; i < plan->tasks.size(); ++i) {
      const auto& t = v.tasks[i];
      ctx_.out << std::setw(5) << i << "  " << std::left << std::setw(8) << t.state << std::right << "  "
               << plan->tasks[i].name;
      if (t.state == "done") ctx_.out << "  (" << std::fixed << std::setprecision(1) << t.runtime_s << " s)";
      if (t.state == "failed") ctx_.out << "  exit " << t.exit_code << ": " << t.reason;
      if (!t.slurm_job.empty() && t.state != "done") ctx_.out << "  [" << t.slurm_job << "]";
      ctx_.out << "\n";
    }
    ctx_.out << v.Count("done") << " done, " << v.Count("failed") << " failed, " << v.Count("running") << " running, "
             << v.Count("queued") << " queued, " << v.Count("pending") << " pending\n";
    if (!v.slurm_note.empty() && !v.submissions.empty()) ctx_.out << "(" << v.slurm_note << ")\n";
    return kExitOk;
  }

  int MergeBatch() {
    auto plan = ReadPlan(results_);
    if (!plan.ok()) return Fail(plan.status());
    const BatchView v = ViewBatch(*plan, true);
    auto t = MergeResults(*plan, v);
    if (!t.ok()) return Fail(t.status());
    auto paths = WriteMerged(*plan, *t);
    if (!paths.ok()) return Fail(paths.status());
    ctx_.out << MergedMarkdown(*plan, *t);
    for (const auto& p : *paths) ctx_.err << "wrote " << p << "\n";
    return t->failed.empty() && t->pending.empty() ? kExitOk : kExitFailure;
  }

  int SubmitBatch() {
    Result<Plan> plan = Status::Failure("");
    if (resume_) {
      if (!manifest_.empty() || !task_.empty())
        return Fail(Status::InvalidArgument("--resume takes the batch recorded in RESULTS: no MANIFEST, no --task"));
      plan = ReadPlan(results_);
    } else {
      if (manifest_.empty()) return Fail(Status::InvalidArgument("MANIFEST is required (or --resume)"));
      plan = Prepare(submit_, !dry_run_);
    }
    if (!plan.ok()) return Fail(plan.status());
    const BatchView v = ViewBatch(*plan, !dry_run_);
    std::vector<size_t> indices;
    size_t busy = 0;
    for (size_t i = 0; i < plan->tasks.size(); ++i) {
      const std::string& s = v.tasks[i].state;
      if (s == "running" || s == "queued") ++busy;
      else if (force_ && !resume_) indices.push_back(i);
      else if (s != "done") indices.push_back(i);
    }
    if (busy) ctx_.err << "saccade-cli batch: " << busy << " tasks are still queued or running and are not resubmitted\n";
    if (indices.empty()) {
      ctx_.out << "batch " << plan->Describe() << ": nothing to submit (" << v.Count("done") << " done)\n";
      return kExitOk;
    }
    if (dry_run_) {
      ctx_.out << SbatchScript(*plan, indices, slurm_opt_, CliExecutable());
      return kExitOk;
    }
    if (force_ && !resume_)
      for (size_t i : indices) std::filesystem::remove(plan->TaskDir(i) + "/status.json");
    auto sub = Submit(*plan, indices, slurm_opt_);
    if (!sub.ok()) return Fail(sub.status());
    ctx_.out << "submitted job " << sub->job_id << ": " << indices.size() << " array tasks ("
             << ArraySpec(indices, slurm_opt_.array_max) << "), script " << sub->script << "\n";
    return kExitOk;
  }

  CLI::App *run_ = nullptr, *one_ = nullptr, *status_ = nullptr, *merge_ = nullptr, *submit_ = nullptr;
  std::string manifest_, task_, results_, output_ext_;
  int jobs_ = 0;
  int64_t index_ = -1;
  bool force_ = false, json_ = false, no_slurm_ = false, slurm_ = false, resume_ = false, dry_run_ = false;
  SlurmOptions slurm_opt_;
};

}  // namespace

std::unique_ptr<Command> MakeBatchCommand(CommandContext ctx) { return std::make_unique<BatchCommand>(ctx); }

}  // namespace saccade::cli
