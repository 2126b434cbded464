// Running a batch on a Slurm cluster: one job-array task per sequence, each
// calling `saccade-cli batch run-one RESULTS --index $SLURM_ARRAY_TASK_ID`,
// with the submissions recorded in RESULTS/slurm.json.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/batch/plan.h"

namespace saccade::cli::batch {

struct SlurmOptions {
  std::string partition, time, mem, account;
  int cpus_per_task = 0;  // 0: 1
  int array_max = 0;      // the %K throttle; 0: none
};

// "0-3,5,7-9" (+ "%K"): the array of task indices.
std::string ArraySpec(const std::vector<size_t>& indices, int array_max);
std::vector<size_t> ParseArraySpec(const std::string& spec);

// Default --mem when none is given: from the largest input (the decoded
// events take about 4x an EVT 2.0 file), at least 1 GiB.
std::string DefaultMemory(const Plan& plan, const std::vector<size_t>& indices);

std::string SbatchScript(const Plan& plan, const std::vector<size_t>& indices, const SlurmOptions& o,
                         const std::string& cli);

struct Submission {
  std::string job_id, script, submitted_utc;
  std::vector<size_t> indices;
};
std::vector<Submission> ReadSubmissions(const std::string& results);
// Writes the script under RESULTS/slurm/, runs sbatch --parsable on it and
// records the job id. $SACCADE_SBATCH replaces the `sbatch` command.
Result<Submission> Submit(const Plan& plan, const std::vector<size_t>& indices, const SlurmOptions& o);

// What Slurm says of the submitted tasks: index -> state (PENDING, RUNNING,
// or, from sacct where accounting is on, COMPLETED, FAILED, CANCELLED ...).
struct SlurmView {
  std::map<size_t, std::string> queued;    // from squeue
  std::map<size_t, std::string> finished;  // from sacct
  std::string note;                        // why either could not be asked
};
SlurmView AskSlurm(const std::vector<Submission>& submissions);

}  // namespace saccade::cli::batch
