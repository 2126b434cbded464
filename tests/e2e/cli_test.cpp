#include <gtest/gtest.h>

#include <sstream>

#include "app/cli/cli_app.h"
#include "engine/core/version.h"
#include "tests/support/run_process.h"

namespace saccade {
namespace {

using test::RunProcess;

TEST(CliTest, VersionPrintsTheProjectVersion) {
  const auto r = RunProcess({SACCADE_CLI_PATH, "--version"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("saccade-cli ") + kVersion + "\n");
}

TEST(CliTest, HelpDescribesUsageAndExitCodes) {
  const auto r = RunProcess({SACCADE_CLI_PATH, "--help"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Usage: saccade-cli"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Exit codes: 0 ok, 1 failure, 2 usage error, 3 bad input"), std::string::npos);
  EXPECT_NE(r.out.find("--log-level"), std::string::npos);
}

TEST(CliTest, UnknownOptionIsAUsageError) {
  const auto r = RunProcess({SACCADE_CLI_PATH, "--frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
}

TEST(CliTest, BadLogLevelIsAUsageError) {
  std::ostringstream out, err;
  EXPECT_EQ(cli::RunCli({"saccade-cli", "--log-level", "loud"}, out, err), cli::kExitUsage);
  EXPECT_NE(err.str().find("loud"), std::string::npos);
}

TEST(CliTest, NoSubcommandPrintsHelpAndIsAUsageError) {
  std::ostringstream out, err;
  EXPECT_EQ(cli::RunCli({"saccade-cli"}, out, err), cli::kExitUsage);
  EXPECT_NE(out.str().find("Usage"), std::string::npos);
}

}  // namespace
}  // namespace saccade
