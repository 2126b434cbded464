// Where each task of a batch stands: done, failed, running, queued or pending,
// from the tasks' records and, after a Slurm submission, from squeue / sacct.
#pragma once

#include <string>
#include <vector>

#include "app/cli/batch/plan.h"
#include "app/cli/batch/slurm.h"

namespace saccade::cli::batch {

struct TaskView {
  std::string state;  // done, failed, running, queued, pending
  std::string reason;
  int exit_code = 0;
  double runtime_s = 0;
  std::string slurm_job;  // the array task that ran or runs it
};

struct BatchView {
  std::vector<TaskView> tasks;  // parallel to the plan's
  std::vector<Submission> submissions;
  std::string slurm_note;
  size_t Count(const std::string& state) const;
};

// `ask_slurm`: ask squeue / sacct about submitted tasks (false: records only).
BatchView ViewBatch(const Plan& plan, bool ask_slurm);

}  // namespace saccade::cli::batch
