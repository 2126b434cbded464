#include "app/cli/cli_app.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <ostream>
#include <sstream>

#include "app/cli/commands.h"
#include "engine/core/check.h"
#include "engine/core/log.h"
#include "engine/core/version.h"

namespace saccade::cli {

namespace {

// Parses args; with `run`, runs the chosen subcommand. Returns the exit code.
int ParseAndRun(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, bool run) {
  CLI::App app{"saccade-cli: the Saccade engine without the workstation (events, calibration, "
               "time-to-collision, detection, annotation, simulation)",
               "saccade-cli"};
  app.set_version_flag("--version", std::string("saccade-cli ") + kVersion);
  app.require_subcommand(0, 1);
  app.fallthrough();
  std::string log_level = "warn";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  app.footer(
      "Exit codes: 0 ok, 1 failure, 2 usage error, 3 bad input.\n"
      "Run 'saccade-cli SUBCOMMAND --help' for the options of one subcommand.");

  CommandContext ctx{out, err};
  std::vector<std::string> own(args.begin() + (args.empty() ? 0 : 1), args.end());
  const auto batch = std::find(own.begin(), own.end(), "batch");
  if (const auto dashes = std::find(batch, own.end(), "--"); batch != own.end() && dashes != own.end()) {
    ctx.after_dashes.assign(dashes + 1, own.end());
    own.erase(dashes, own.end());
  }
  std::vector<std::unique_ptr<Command>> commands = MakeCommands(ctx);
  for (auto& c : commands) c->Register(app);

  std::vector<std::string> rev(own.rbegin(), own.rend());
  try {
    app.parse(rev);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::CallForVersion&) {
    out << app.version() << "\n";
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    err << "saccade-cli: " << e.what() << "\n";
    err << "Run 'saccade-cli --help' for usage.\n";
    return kExitUsage;
  }

  LogLevel level;
  if (!ParseLogLevel(log_level, &level)) {
    err << "saccade-cli: --log-level '" << log_level << "' is not one of trace, debug, info, warn, error, off\n";
    return kExitUsage;
  }
  if (!run) return kExitOk;
  SetLogLevel(level);

  for (auto& c : commands) {
    if (c->Selected()) {
      try {
        return c->Run();
      } catch (const CheckError& e) {
        err << "saccade-cli: internal error: " << e.what() << "\n";
        return kExitFailure;
      } catch (const std::exception& e) {
        err << "saccade-cli: " << e.what() << "\n";
        return kExitFailure;
      }
    }
  }
  out << app.help();
  return app.get_subcommands().empty() ? kExitUsage : kExitOk;
}

}  // namespace

int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return ParseAndRun(args, out, err, true);
}

int CheckCliArgs(const std::vector<std::string>& args, std::ostream& err) {
  std::ostringstream out;
  return ParseAndRun(args, out, err, false);
}

}  // namespace saccade::cli
