// saccade-cli calibrate event: an event camera alone from blinking-checkerboard
// recordings (one pose per still interval; a short file is one pose).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "calibration/blink.h"

namespace saccade::cli {

struct CalibrateEventArgs {
  std::vector<std::string> recordings;
  std::string session, board, detector = "auto", model = "radtan", out, views_dir, corners = "auto";
  double square = 0;
  int64_t period_us = 0;  // 0: measured per recording
  bool json = false, full_distortion = false, fix_k3 = false, fix_aspect = false, zero_tangential = false;
  InputArgs input;
};

// Registers the subcommand's options on `app`.
void AddCalibrateEventOptions(CLI::App* app, CalibrateEventArgs* args);
// Returns the exit code; messages go to ctx.err prefixed with "saccade-cli calibrate: ".
int RunCalibrateEvent(CalibrateEventArgs& args, const CLI::App& app, CommandContext ctx);

}  // namespace saccade::cli
