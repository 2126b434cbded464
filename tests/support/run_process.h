// Runs a program and captures its exit code and output (for end-to-end tests).
#pragma once

#include <string>
#include <vector>

namespace saccade::test {

struct ProcessResult {
  int exit_code = -1;  // the program's exit status, or 128 + signal
  std::string out;
  std::string err;
};

ProcessResult RunProcess(const std::vector<std::string>& argv);

}  // namespace saccade::test
