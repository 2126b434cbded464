// saccade-cli info FILE [--json]: what a recording holds.
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>

#include "engine/core/json_file.h"
#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "engine/io/frames.h"
#include "engine/io/open.h"
#include "engine/io/reader.h"
#include "engine/session/session_file.h"

namespace saccade::cli {

namespace {

class InfoCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("info", "Print format, geometry, event count, time range and streams of a recording");
    sub_->add_option("FILE", path_, "Recording (any readable event format, or a .sxc cache)")->required();
    sub_->add_flag("--json", json_, "Print one JSON object instead of text");
    AddInputOptions(sub_, &input_);
  }

  int Run() override {
    if (LooksLikeFrames(path_)) return RunFrames();
    // Without the cache, the facts come from a decoding pass that keeps no events.
    if (input_.no_cache && !IsSessionFile(path_)) {
      if (Status st = ApplyInputArgs(input_); !st.ok()) return Fail(st);
      TerminalProgress line(ctx_.err);
      auto info = io::ScanRecording(path_, input_.open.read, line.progress());
      if (!info.ok()) return Fail(info.status());
      return Print(*info, "");
    }
    // `info` reads no events back: a cache it builds is for the next open, and
    // goes to the disk without filling the page cache on the way.
    input_.open.cache_past_page_cache = true;
    auto rec = OpenInput(path_, input_, ctx_.err);
    if (!rec.ok()) return Fail(rec.status());
    return Print((*rec)->info, (*rec)->cache_path);
  }

 private:
  int Print(const io::SourceInfo& i, const std::string& cache_path) {
    if (json_) {
      nlohmann::json j = i;
      j["cache"] = cache_path;
      ctx_.out << DumpJson(j, 2) << "\n";
      return kExitOk;
    }
    auto& o = ctx_.out;
    const auto row = [&](const char* k, const std::string& v) { o << std::left << std::setw(12) << k << v << "\n"; };
    row("path", i.path);
    row("format", i.format);
    row("width", std::to_string(i.width) + (i.geometry_from_data ? " (from data)" : ""));
    row("height", std::to_string(i.height) + (i.geometry_from_data ? " (from data)" : ""));
    row("events", std::to_string(i.event_count));
    row("on_events", std::to_string(i.on_events));
    row("t_first_us", std::to_string(i.t_first_us));
    row("t_last_us", std::to_string(i.t_last_us));
    std::ostringstream dur;
    dur << std::fixed << std::setprecision(6) << (i.t_last_us - i.t_first_us) * 1e-6;
    row("duration_s", dur.str());
    std::string streams;
    for (const auto& s : i.streams) streams += (streams.empty() ? "" : ", ") + s.name + " (" + std::to_string(s.count) + ")";
    row("streams", streams);
    if (!i.metadata.empty()) o << "metadata\n";
    for (const auto& [k, v] : i.metadata) o << "  " << k << " = " << v << "\n";
    for (const auto& w : i.warnings) row("warning", w);
    return kExitOk;
  }

  static bool LooksLikeFrames(const std::string& path) {
    if (std::filesystem::is_directory(path)) return true;
    const std::string ext = io::LowerExtension(path);
    for (const char* v : {".mp4", ".avi", ".mkv", ".mov", ".m4v", ".webm"})
      if (ext == v) return true;
    return false;
  }

  // Frame sources: kind, count, size and time range.
  int RunFrames() {
    auto src = io::OpenFrames(path_);
    if (!src.ok()) return Fail(src.status());
    const io::FrameSource& f = **src;
    const int64_t t0 = f.size() ? f.timestamps().front() : 0, t1 = f.size() ? f.timestamps().back() : 0;
    if (json_) {
      nlohmann::json j = {{"path", path_}, {"format", f.kind()},   {"width", f.width()}, {"height", f.height()},
                          {"frames", f.size()}, {"t_first_us", t0}, {"t_last_us", t1}};
      ctx_.out << DumpJson(j, 2) << "\n";
      return kExitOk;
    }
    ctx_.out << "path        " << path_ << "\nformat      " << f.kind() << "\nwidth       " << f.width()
             << "\nheight      " << f.height() << "\nframes      " << f.size() << "\nt_first_us  " << t0
             << "\nt_last_us   " << t1 << "\nstreams     frames (" << f.size() << ")\n";
    return kExitOk;
  }

  std::string path_;
  bool json_ = false;
  InputArgs input_;
};

}  // namespace

std::unique_ptr<Command> MakeInfoCommand(CommandContext ctx) { return std::make_unique<InfoCommand>(ctx); }

}  // namespace saccade::cli
