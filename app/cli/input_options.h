// The input options every saccade-cli subcommand that reads a recording accepts,
// and opening the input with a progress line on a terminal.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <ostream>
#include <string>

#include "engine/io/open.h"

namespace saccade::cli {

struct InputArgs {
  io::OpenOptions open;
  std::string size;  // WxH
  bool no_cache = false;
};

// --format --columns --separator --header --time-unit --subpixel --size --salvage
// --no-cache --cache-dir
void AddInputOptions(CLI::App* app, InputArgs* args);

// Opens `path` with the options; progress goes to `err` when it is a terminal.
Result<std::unique_ptr<io::Recording>> OpenInput(const std::string& path, InputArgs& args, std::ostream& err);

}  // namespace saccade::cli
