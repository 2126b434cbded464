// Runs saccade-cli in process, as a user would on the command line.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "app/cli/cli_app.h"

namespace saccade::test {

// Returns the exit code; stdout goes to *out, stderr to *err when given.
inline int Cli(const std::vector<std::string>& args, std::string* out, std::string* err = nullptr) {
  std::ostringstream o, e;
  std::vector<std::string> argv = {"saccade-cli"};
  argv.insert(argv.end(), args.begin(), args.end());
  const int c = cli::RunCli(argv, o, e);
  *out = o.str();
  if (err) *err = e.str();
  return c;
}

}  // namespace saccade::test
