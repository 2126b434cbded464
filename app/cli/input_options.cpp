#include "app/cli/input_options.h"

#include <unistd.h>

#include <cstdio>

#include "engine/session/open_input.h"

namespace saccade::cli {

void AddInputOptions(CLI::App* app, InputArgs* a) {
  io::ReadOptions& r = a->open.read;
  app->add_option("--format", r.format, "Reader: auto, raw, evt2, evt21, evt3, dat, aedat4, aedat3, aedat2, hdf5, csv, npy, sxc")
      ->capture_default_str()->group("Input");
  app->add_option("--columns", r.columns, "Text/npy column order, a permutation of t,x,y,p (e.g. x,y,p,t)")
      ->group("Input");
  app->add_option("--separator", r.separator, "Text field separator: auto, comma, space, tab")
      ->capture_default_str()->group("Input");
  app->add_option("--header", r.header, "Text header line: auto, yes, no")->capture_default_str()->group("Input");
  app->add_option("--time-unit", r.time_unit, "Unit of t in text/npy files: auto (fractional = s, integer = us), s, ms, us")
      ->capture_default_str()->group("Input");
  app->add_flag("--subpixel", r.subpixel, "Keep sub-pixel x, y of float coordinates")->group("Input");
  app->add_option("--size", a->size, "Sensor size WIDTHxHEIGHT for files that do not carry it")->group("Input");
  app->add_flag("--salvage", r.salvage, "Keep what decodes before the first damage instead of failing")->group("Input");
  app->add_flag("--no-cache", a->no_cache, "Decode into memory; neither read nor write the native cache")->group("Input");
  app->add_option("--cache-dir", a->open.cache_dir, "Folder of the native cache (default: XDG cache)")->group("Input");
  app->add_flag("--allow-outside-paths", a->open.allow_outside_paths,
                "Open a session whose entries climb out of its folder (../); only for sessions you trust")
      ->group("Input");
}

TerminalProgress::TerminalProgress(std::ostream& err, std::string label) : err_(err), tty_(::isatty(2) != 0) {
  if (!tty_) return;
  progress_ = Progress([this, label = std::move(label)](double f, const std::string& stage) {
    const std::string text = label.empty() ? stage : stage.empty() ? label : label + " " + stage;
    char line[128];
    std::snprintf(line, sizeof(line), "\r%-30s %5.1f%%", text.c_str(), 100.0 * f);
    err_ << line << std::flush;
    return true;
  });
}

TerminalProgress::~TerminalProgress() {
  if (tty_) err_ << "\r" << std::string(40, ' ') << "\r" << std::flush;
}

Status ApplyInputArgs(InputArgs& a) {
  if (!a.size.empty()) SACCADE_RETURN_IF_ERROR(a.open.read.set_size(a.size));
  a.open.use_cache = !a.no_cache;
  return Status::Ok();
}

Result<std::unique_ptr<io::Recording>> OpenInput(const std::string& path, InputArgs& a, std::ostream& err) {
  SACCADE_RETURN_IF_ERROR(ApplyInputArgs(a));
  TerminalProgress line(err);
  auto rec = OpenEventInput(path, a.open, line.progress());
  return rec;
}

}  // namespace saccade::cli
