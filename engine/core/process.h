// Child processes: starting a program with its output in files, waiting for it,
// and running one to its end with its output captured (batch tasks, the
// scheduler's commands, end-to-end tests).
#pragma once

#include <sys/types.h>

#include <functional>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade {

// Starts argv[0] (searched on PATH when it has no '/') with stdout and stderr
// written to the files given ("" = inherited) and stdin from /dev/null.
Result<pid_t> Spawn(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path);

struct ExitStatus {
  int code = -1;    // the exit status, or 128 + the signal
  int signal = 0;   // the signal that ended it, 0 if it exited
};
// Waits for the child. A signal that interrupts the wait calls `on_interrupt`
// (to pass a stop request on to the child, say) and the wait goes on.
ExitStatus Wait(pid_t pid, const std::function<void()>& on_interrupt = {});

struct Captured {
  int exit_code = -1;
  std::string out, err;
};
// Runs argv to its end and returns what it printed.
Result<Captured> RunCapture(const std::vector<std::string>& argv);

// This machine's host name.
std::string HostName();

}  // namespace saccade
