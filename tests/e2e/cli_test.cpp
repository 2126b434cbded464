#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "app/cli/cli_app.h"
#include "engine/core/version.h"
#include <nlohmann/json.hpp>

#include "tests/support/event_encoders.h"
#include "tests/support/run_process.h"
#include "tests/support/test_data.h"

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

namespace saccade {
namespace {

using test::RunProcess;

std::string Real(const std::string& name) { return test::RealData(name); }

// saccade-cli info --json on a sample, without touching the user's cache.
nlohmann::json InfoJson(const std::string& path) {
  const auto r = RunProcess({SACCADE_CLI_PATH, "info", path, "--json", "--no-cache"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST(CliInfoTest, EverySamplePrintsItsFacts) {
  struct Want {
    const char* file;
    const char* format;
    int width, height;
    uint64_t events, on;
    int64_t t_first, t_last;
  };
  const Want wants[] = {{"evt3_sample.raw", "evt3", 1280, 720, 219596, 115532, 11718656, 11772513},
                        {"evt2_sample.raw", "evt2", 640, 480, 539481, 367855, 1317888, 1367888},
                        {"sample_ncars.dat", "dat", 78, 42, 2009, 1350, 0, 99952},
                        {"evt3_sample.npy", "npy", 1280, 720, 219596, 115532, 11718656, 11772513}};
  for (const Want& w : wants) {
    const auto j = InfoJson(Real(w.file));
    EXPECT_EQ(j["format"], w.format) << w.file;
    EXPECT_EQ(j["width"], w.width) << w.file;
    EXPECT_EQ(j["height"], w.height) << w.file;
    EXPECT_EQ(j["events"], w.events) << w.file;
    EXPECT_EQ(j["on_events"], w.on) << w.file;
    EXPECT_EQ(j["t_first_us"], w.t_first) << w.file;
    EXPECT_EQ(j["t_last_us"], w.t_last) << w.file;
    ASSERT_FALSE(j["streams"].empty());
    EXPECT_EQ(j["streams"][0]["name"], "events");
  }
  const auto a = InfoJson(Real("sample.aedat4"));
  EXPECT_EQ(a["format"], "aedat4");
  EXPECT_EQ(a["width"], 320);
  ASSERT_EQ(a["streams"].size(), 2u);
  EXPECT_EQ(a["streams"][1]["name"], "imu");
  EXPECT_GT(a["streams"][1]["count"].get<int>(), 0);
}

// A file name that is not UTF-8 (Latin-1 "café") could not go into the cache's
// metadata nor the JSON output: both threw. Such bytes are now written as U+FFFD.
TEST(CliInfoTest, AFileNameThatIsNotUtf8OpensAndPrintsValidJson) {
  const std::string dir = test::ScratchDir("latin1");
  const std::string path = dir + "/caf\xe9.raw";
  test::WriteFile(path, test::ReadFile(Real("evt2_sample.raw")));
  const auto r = RunProcess({SACCADE_CLI_PATH, "info", path, "--json", "--cache-dir", dir + "/cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["events"], 539481);
  EXPECT_NE(j["path"].get<std::string>().find("caf\xef\xbf\xbd.raw"), std::string::npos);
  // And again from the cache it wrote.
  const auto again = RunProcess({SACCADE_CLI_PATH, "info", path, "--cache-dir", dir + "/cache"});
  EXPECT_EQ(again.exit_code, 0) << again.err;
}

// Without the cache, info decodes once and keeps no events; it says what the
// opened recording says.
TEST(CliInfoTest, WithoutTheCacheItSaysWhatOpeningSays) {
  const std::string cache = test::ScratchDir("cache");
  for (const char* file : {"evt2_sample.raw", "sample.aedat4", "sample_ncars.dat"}) {
    const auto r = RunProcess({SACCADE_CLI_PATH, "info", Real(file), "--json", "--cache-dir", cache});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto cached = nlohmann::json::parse(r.out), scanned = InfoJson(Real(file));
    EXPECT_NE(cached["cache"], "") << file;
    EXPECT_EQ(scanned["cache"], "") << file;
    cached.erase("cache");
    scanned.erase("cache");
    EXPECT_EQ(scanned, cached) << file;
  }
}

TEST(CliInfoTest, TextOutputHasOneFactPerLine) {
  const auto r = RunProcess({SACCADE_CLI_PATH, "info", Real("evt3_sample.raw"), "--no-cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* line : {"format      evt3\n", "width       1280\n", "events      219596\n",
                           "on_events   115532\n", "t_first_us  11718656\n", "t_last_us   11772513\n"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << " in\n" << r.out;
}

TEST(CliConvertTest, CutToCsvAndBackToRaw) {
  const std::string dir = test::ScratchDir("");
  const std::string csv = dir + "/cut.csv", raw = dir + "/cut.raw";
  auto r = RunProcess({SACCADE_CLI_PATH, "convert", Real("evt2_sample.raw"), csv, "--from", "1320000", "--to",
                       "1330000", "--no-cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote "), std::string::npos);
  r = RunProcess({SACCADE_CLI_PATH, "convert", csv, raw, "--size", "640x480", "--no-cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = InfoJson(csv), b = InfoJson(raw);
  EXPECT_EQ(a["events"], b["events"]);
  EXPECT_GE(a["t_first_us"].get<int64_t>(), 1320000);
  EXPECT_LT(a["t_last_us"].get<int64_t>(), 1330000);
  EXPECT_EQ(b["format"], "evt2");
  EXPECT_EQ(b["width"], 640);
  // Through the cache the same cut comes out byte for byte.
  r = RunProcess({SACCADE_CLI_PATH, "convert", Real("evt2_sample.raw"), dir + "/cached.csv", "--from", "1320000",
                  "--to", "1330000", "--cache-dir", dir + "/cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::ReadFile(dir + "/cached.csv"), test::ReadFile(csv));
}

TEST(CliConvertTest, EncodingAndCompressionApplyToTheirFormatsOnly) {
  const std::string dir = test::ScratchDir("");
  auto r = RunProcess({SACCADE_CLI_PATH, "convert", Real("evt2_sample.raw"), dir + "/o.raw", "--encoding", "evt3",
                       "--no-cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(InfoJson(dir + "/o.raw")["format"], "evt3");
  EXPECT_EQ(InfoJson(dir + "/o.raw")["events"], 539481);
  // Streamed from the decoder (--no-cache) or written from the cache: the same bytes.
  r = RunProcess({SACCADE_CLI_PATH, "convert", Real("evt2_sample.raw"), dir + "/cached.raw", "--encoding", "evt3",
                  "--cache-dir", dir + "/cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(test::ReadFile(dir + "/cached.raw") == test::ReadFile(dir + "/o.raw"));
  r = RunProcess({SACCADE_CLI_PATH, "convert", Real("evt2_sample.raw"), dir + "/o.h5", "--compression", "zstd",
                  "--no-cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(InfoJson(dir + "/o.h5")["events"], 539481);
  r = RunProcess({SACCADE_CLI_PATH, "convert", Real("evt2_sample.raw"), dir + "/o.csv", "--compression", "zstd"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--compression applies to .h5"), std::string::npos) << r.err;
  r = RunProcess({SACCADE_CLI_PATH, "convert", Real("evt2_sample.raw"), dir + "/o2.raw", "--encoding", "evt4"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("evt2 or evt3"), std::string::npos) << r.err;
}

TEST(CliCacheTest, ListPruneLimitAndClear) {
  const std::string dir = test::ScratchDir("");
  const std::string cache = dir + "/cache";
  for (const char* f : {"evt2_sample.raw", "sample_ncars.dat"})
    ASSERT_EQ(RunProcess({SACCADE_CLI_PATH, "info", Real(f), "--cache-dir", cache}).exit_code, 0);
  test::WriteFile(cache + "/0000000000000000-x.raw.sxc.tmp.1", std::string(5000, 'x'));  // a killed writer's
  auto r = RunProcess({SACCADE_CLI_PATH, "cache", "--dir", cache, "list", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["entries"].size(), 2u);
  EXPECT_EQ(j["temporaries"], 1);
  EXPECT_EQ(j["limit_origin"], "default");
  r = RunProcess({SACCADE_CLI_PATH, "cache", "--dir", cache, "limit", "64M"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("limit 64.0 MiB (settings)"), std::string::npos) << r.out;
  // Pruning to less than the larger cache keeps the smaller one (the N-CARS crop, used last).
  const uint64_t small = j["entries"][1]["bytes"].get<uint64_t>();
  r = RunProcess({SACCADE_CLI_PATH, "cache", "--dir", cache, "prune", "--max-size", std::to_string(small)});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("removed 1 cache(s)"), std::string::npos) << r.out;
  j = nlohmann::json::parse(RunProcess({SACCADE_CLI_PATH, "cache", "--dir", cache, "list", "--json"}).out);
  ASSERT_EQ(j["entries"].size(), 1u);
  EXPECT_NE(j["entries"][0]["source"].get<std::string>().find("sample_ncars.dat"), std::string::npos);
  EXPECT_EQ(j["temporaries"], 0);
  r = RunProcess({SACCADE_CLI_PATH, "cache", "--dir", cache, "prune", "--max-size", "12Q"});
  EXPECT_EQ(r.exit_code, 2);
  r = RunProcess({SACCADE_CLI_PATH, "cache", "--dir", cache, "clear"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(RunProcess({SACCADE_CLI_PATH, "cache", "--dir", cache, "list", "--json"}).out)
                ["entries"].size(), 0u);
}

TEST(CliBadInputTest, ClearMessageAndExitCode3) {
  const std::string dir = test::ScratchDir("");
  test::WriteFile(dir + "/junk.raw", "% evt 3.0\n% end\n" + std::string("\x00\x80\x00\x90", 4));
  auto r = RunProcess({SACCADE_CLI_PATH, "info", dir + "/junk.raw", "--no-cache"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("junk.raw"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("byte "), std::string::npos) << r.err;

  r = RunProcess({SACCADE_CLI_PATH, "info", dir + "/missing.raw"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;

  r = RunProcess({SACCADE_CLI_PATH, "info", Real("evt2_sample.raw"), "--size", "huge"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--size"), std::string::npos) << r.err;

  r = RunProcess({SACCADE_CLI_PATH, "convert", Real("sample_ncars.dat"), dir + "/out.mp4", "--no-cache"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(".csv"), std::string::npos) << r.err;
}

TEST(CliBadInputTest, ASessionReachingOutsideItsFolderNeedsConsent) {
  const std::string dir = test::ScratchDir("");
  std::filesystem::create_directories(dir + "/shared/session");
  const std::string events = dir + "/outside.raw";
  test::WriteFile(events, test::ReadFile(Real("evt2_sample.raw")));
  const std::string session = dir + "/shared/session/s.saccade";
  test::WriteFile(session, R"({"saccade_session": 1, "sources": {"events": "../../outside.raw"}})");
  auto r = RunProcess({SACCADE_CLI_PATH, "info", session, "--no-cache"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("outside its folder"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sources.events = ../../outside.raw"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--allow-outside-paths"), std::string::npos) << r.err;
  r = RunProcess({SACCADE_CLI_PATH, "info", session, "--no-cache", "--allow-outside-paths", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["events"].get<long long>(), 0);
}

TEST(CliCacheTest, SecondInfoMapsTheCache) {
  const std::string dir = test::ScratchDir("");
  const auto a = RunProcess({SACCADE_CLI_PATH, "info", Real("sample_ncars.dat"), "--json", "--cache-dir", dir});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto ja = nlohmann::json::parse(a.out);
  const std::string cache = ja["cache"];
  EXPECT_EQ(cache.rfind(dir, 0), 0u) << cache;
  const auto b = RunProcess({SACCADE_CLI_PATH, "info", cache, "--json"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(b.out)["events"], 2009);
}

}  // namespace
}  // namespace saccade

namespace saccade {
namespace {

TEST(CliInfoTest, ImageFolderPrintsFrameFacts) {
  const std::string dir = test::ScratchDir("");
  // Two 1x1 PGM images are enough for OpenCV; the timestamps say where they sit.
  test::WriteFile(dir + "/a.pgm", "P5\n1 1\n255\n\x10");
  test::WriteFile(dir + "/b.pgm", "P5\n1 1\n255\n\x20");
  test::WriteFile(dir + "/images.txt", "0.25 a.pgm\n0.5 b.pgm\n");
  const auto r = test::RunProcess({SACCADE_CLI_PATH, "info", dir, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "images");
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["t_first_us"], 250000);
  EXPECT_EQ(j["t_last_us"], 500000);
}

}  // namespace
}  // namespace saccade

namespace saccade {
namespace {

TEST(CliDemoTest, ListNamesEveryScenarioAndItsOptions) {
  const auto r = test::RunProcess({SACCADE_CLI_PATH, "demo", "--list"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"forward-collision", "slider", "calibration-rig", "car-park", "drone-obstacle",
                        "ventral-landing", "divergence_end=0.15", "speed_mm_s=1000", "threshold_pos=0.15", "refractory_us=10"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

// Generates each scenario small and renders a picture of it into the build tree
// (scratch/CliDemoTest.*), for a person to look at.
TEST(CliDemoTest, EveryScenarioGeneratesOpensAndRenders) {
  struct Case {
    const char* name;
    std::vector<std::string> extra;
    const char* at_us;
  };
  const Case cases[] = {{"forward-collision", {"--duration-s", "0.3"}, "250000"},
                        {"slider", {"--duration-s", "0.5"}, "450000"},
                        {"calibration-rig", {"--option", "poses=3", "--option", "hold_s=0.05", "--option", "move_s=0.05"}, "40000"},
                        {"car-park", {"--duration-s", "0.3"}, "250000"},
                        {"drone-obstacle", {"--duration-s", "0.4", "--option", "throw_at_s=0.05"}, "300000"},
                        {"ventral-landing", {"--duration-s", "0.5"}, "400000"}};
  for (const Case& c : cases) {
    const std::string dir = test::ScratchDir(c.name);
    std::vector<std::string> args = {SACCADE_CLI_PATH, "demo", c.name, "-o", dir, "--seed", "1", "--option", "scale=0.25"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    auto r = test::RunProcess(args);
    ASSERT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
    EXPECT_NE(r.out.find("events"), std::string::npos) << r.out;
    const auto info = test::RunProcess({SACCADE_CLI_PATH, "info", dir + "/session.saccade", "--json", "--no-cache"});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_GT(nlohmann::json::parse(info.out)["events"].get<int64_t>(), 0) << c.name;
    const std::string png = dir + "/render.png";
    r = test::RunProcess({SACCADE_CLI_PATH, "render", dir + "/session.saccade", "-o", png, "--at", c.at_us, "--no-cache"});
    ASSERT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
    EXPECT_GT(test::ReadFile(png).size(), 1000u) << c.name;
  }
}

// The render caption uses the workstation's time base: seconds since the recording's
// start, with the sensor's clock beside it (the EVT3 sample's clock starts at 11.74 s).
TEST(CliRenderTest, TheCaptionIsOnTheRecordingsTimeBase) {
  const std::string dir = test::ScratchDir("render_time_base");
  const std::string raw = test::RealData("evt3_sample.raw");
  const auto info = test::RunProcess({SACCADE_CLI_PATH, "info", raw, "--json", "--cache-dir", dir + "/cache"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const int64_t first = nlohmann::json::parse(info.out)["t_first_us"].get<int64_t>();
  ASSERT_GT(first, 11000000);
  const std::string at = std::to_string(first + 21300);
  auto r = test::RunProcess({SACCADE_CLI_PATH, "render", raw, "-o", dir + "/r.png", "--at", at, "--cache-dir", dir + "/cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("t = 0.021 s (sensor clock " + at + " us)"), std::string::npos) << r.out;
  r = test::RunProcess(
      {SACCADE_CLI_PATH, "render", raw, "-o", dir + "/a.png", "--at", at, "--absolute-time", "--cache-dir", dir + "/cache"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("t = 11.7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(sensor clock)"), std::string::npos) << r.out;
}

TEST(CliDemoTest, BadScenarioOrOptionIsAUsageError) {
  auto r = test::RunProcess({SACCADE_CLI_PATH, "demo", "moon-landing", "-o", test::ScratchDir("")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--list"), std::string::npos) << r.err;
  r = test::RunProcess({SACCADE_CLI_PATH, "demo", "slider", "-o", test::ScratchDir(""), "--option", "nonsense"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("key=value"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace saccade
