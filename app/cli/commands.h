// Subcommands of saccade-cli. Each lives in its own file and registers its options
// on the shared CLI11 parser; RunCli() calls Run() on the one the user chose.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "app/cli/cli_app.h"
#include "engine/core/status.h"

namespace saccade::cli {

struct CommandContext {
  std::ostream& out;
  std::ostream& err;
  // `saccade-cli batch ... -- ARGS`: the ARGS, the task's own options, which
  // CLI11 would otherwise read as positionals of the top-level command.
  std::vector<std::string> after_dashes = {};
};

class Command {
 public:
  explicit Command(CommandContext ctx) : ctx_(ctx) {}
  virtual ~Command() = default;
  virtual void Register(CLI::App& app) = 0;
  // Returns the exit code.
  virtual int Run() = 0;
  bool Selected() const { return sub_ != nullptr && sub_->parsed(); }

 protected:
  // Prints "saccade-cli NAME: message" and returns the exit code of the status.
  int Fail(const Status& st) const;
  CommandContext ctx_;
  CLI::App* sub_ = nullptr;
};

std::vector<std::unique_ptr<Command>> MakeCommands(CommandContext ctx);

}  // namespace saccade::cli
