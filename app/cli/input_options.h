// The input options every saccade-cli subcommand that reads a recording accepts,
// and opening the input with a progress line on a terminal.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <ostream>
#include <string>

#include "engine/core/progress.h"
#include "engine/io/open.h"

namespace saccade::cli {

struct InputArgs {
  io::OpenOptions open;
  std::string size;  // WxH
  bool no_cache = false;
};

// --format --columns --separator --header --time-unit --subpixel --size --salvage
// --no-cache --cache-dir --allow-outside-paths
void AddInputOptions(CLI::App* app, InputArgs* args);

// The open options the arguments give (--size parsed, --no-cache applied).
Status ApplyInputArgs(InputArgs& a);

// A progress line ("label stage  42.0%") on `err` when it is a terminal, cleared
// when this goes out of scope; progress() reports nowhere otherwise.
class TerminalProgress {
 public:
  explicit TerminalProgress(std::ostream& err, std::string label = std::string());
  ~TerminalProgress();
  TerminalProgress(const TerminalProgress&) = delete;
  TerminalProgress& operator=(const TerminalProgress&) = delete;
  const Progress& progress() const { return progress_; }

 private:
  std::ostream& err_;
  bool tty_;
  Progress progress_;
};

// Opens `path` with the options; progress goes to `err` when it is a terminal.
Result<std::unique_ptr<io::Recording>> OpenInput(const std::string& path, InputArgs& args, std::ostream& err);

}  // namespace saccade::cli
