// The saccade-cli application: builds the CLI11 parser with every subcommand and
// runs it. Exit codes: 0 ok, 1 failure, 2 usage, 3 bad input.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace saccade::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitBadInput = 3;

// Runs saccade-cli with argv-style arguments (args[0] is the program name),
// writing normal output to `out` and diagnostics to `err`. Returns the exit code.
int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// Parses args as RunCli does, without running anything: kExitOk, or kExitUsage
// with CLI11's message on `err` (a batch checks its tasks' options this way).
int CheckCliArgs(const std::vector<std::string>& args, std::ostream& err);

}  // namespace saccade::cli
