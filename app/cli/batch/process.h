// Child processes of a batch: every task runs in its own process, so a crash or
// a bad file fails that task only; and the scheduler's commands (sbatch, squeue).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::cli::batch {

// Starts argv[0] (searched on PATH when it has no '/') with stdout and stderr
// written to the files given ("" = inherited) and stdin from /dev/null.
Result<pid_t> Spawn(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path);

struct ExitStatus {
  int code = -1;    // the exit status, or 128 + the signal
  int signal = 0;   // the signal that ended it, 0 if it exited
};
// Waits for the child (through EINTR); `nohang` returns code -1 while it runs.
ExitStatus Wait(pid_t pid, bool nohang = false);

struct Captured {
  int exit_code = -1;
  std::string out, err;
};
// Runs argv to its end and returns what it printed.
Result<Captured> RunCapture(const std::vector<std::string>& argv);

// The saccade-cli executable that runs the tasks: $SACCADE_CLI, else this process's own.
std::string CliExecutable();

}  // namespace saccade::cli::batch
