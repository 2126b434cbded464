// A batch's plan (RESULTS/batch.json): the task, its options and, per sequence,
// the exact saccade-cli command that runs it; and each task's record under
// RESULTS/tasks/NAME/ (status.json written last, so a task is done exactly
// when its status says so).
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "app/cli/batch/manifest.h"
#include "engine/core/status.h"

namespace saccade::cli::batch {

// ttc, detect, eval-coco, calibrate-event-rgb, convert, render.
const std::vector<std::string>& TaskNames();
bool IsJsonTask(const std::string& task);  // its command prints a JSON summary

struct PlannedTask {
  std::string name, input;
  std::vector<std::string> argv;  // saccade-cli's arguments, without the program
  std::string output;             // convert, render: the file the command writes
  std::string error;              // set: the task fails with this and is not run
  int error_exit = 0;             // and this exit code: 3 a bad entry, 2 options that do not parse
  int64_t input_bytes = 0;        // the sequence's size (a session: its folder)
};

struct Plan {
  std::string task;
  std::vector<std::string> args;  // the task's own options, as given
  std::string output_ext;         // convert: the output's extension
  std::string manifest, results;  // absolute
  std::vector<PlannedTask> tasks;
  std::string TaskDir(size_t i) const { return results + "/tasks/" + tasks[i].name; }
  // "ttc --method all": the task as the user wrote it.
  std::string Describe() const;
};

// Builds the plan and checks every command's options with saccade-cli's own
// parser: an error in the task's options (the same for every sequence) is
// returned at once (kInvalidArgument); an entry whose overrides do not parse
// gets the error on its own task only.
Result<Plan> MakePlan(const Manifest& manifest, const std::string& task, const std::vector<std::string>& args,
                      const std::string& output_ext, const std::string& results);

nlohmann::json PlanJson(const Plan& plan);
Status WritePlan(const Plan& plan);
Result<Plan> ReadPlan(const std::string& results);
// Whether two plans run the same commands (task, options and sequences).
bool SamePlan(const Plan& a, const Plan& b);

struct TaskStatus {
  std::string state;  // done or failed
  int exit_code = 0, signal = 0;
  std::string reason;  // why it failed (the command's last message, the signal, the pre-run error)
  double runtime_s = 0;
  std::string host, finished_utc, slurm_job;
  std::vector<std::string> argv;
};
std::optional<TaskStatus> ReadTaskStatus(const std::string& task_dir);
Status WriteTaskStatus(const std::string& task_dir, const TaskStatus& s);
// Whether a run of the task began (run-one writes started.json first).
bool TaskStarted(const std::string& task_dir);
// Done with the plan's current command for it (an edited override redoes it).
bool TaskDone(const Plan& plan, size_t i);

std::string UtcNow();

// The saccade-cli executable that runs the tasks: $SACCADE_CLI, else this process's own.
std::string CliExecutable();

}  // namespace saccade::cli::batch
