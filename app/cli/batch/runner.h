// Running a batch's tasks: run-one (one task in a child process, its record
// written atomically; the same on this machine and in a Slurm array task) and
// a local run of every unfinished task with N workers.
#pragma once

#include <ostream>

#include "app/cli/batch/plan.h"

namespace saccade::cli::batch {

// Runs task i of the plan and records it; returns the task's exit code.
// SIGTERM / SIGINT stop the task's process and record the task as failed.
int RunOne(const Plan& plan, size_t i, std::ostream& err);

struct LocalRunOptions {
  int jobs = 0;  // 0: one per core
  bool force = false;  // redo finished tasks too
};
// Runs every task not done with `jobs` run-one processes at a time, with a
// progress line (and ETA) on a terminal; Ctrl-C stops the running tasks and
// returns 130. Returns 0 when every task is done, 1 when any failed.
int RunLocal(const Plan& plan, const LocalRunOptions& o, std::ostream& out, std::ostream& err);

}  // namespace saccade::cli::batch
