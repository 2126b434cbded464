#include "engine/session/session_file.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/session/open_input.h"

#include <filesystem>
#include <gtest/gtest.h>

#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

// Found by fuzz-session: nlohmann-json reports a number too large for any type as
// out_of_range, not as a parse error; it escaped ReadSessionFile.
TEST(SessionFileTest, DamagedJsonIsABadInputError) {
  const std::string dir = test::ScratchDir("");
  test::WriteFile(dir + "/big.saccade", "{\"saccade_session\": 1, \"seed\": 1" + std::string(400, '6') + "}");
  const auto big = ReadSessionFile(dir + "/big.saccade");
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.status().code(), StatusCode::kBadInput);
  EXPECT_NE(big.status().message().find("big.saccade: not valid JSON"), std::string::npos) << big.status().message();

  test::WriteFile(dir + "/cut.saccade", "{\"saccade_session\": 1, \"sources\": {\"events\": ");
  const auto cut = ReadSessionFile(dir + "/cut.saccade");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.status().message().find("cut.saccade: not valid JSON at byte"), std::string::npos) << cut.status().message();

  test::WriteFile(dir + "/types.saccade", "{\"saccade_session\": 1, \"sources\": [1, 2]}");
  const auto types = ReadSessionFile(dir + "/types.saccade");
  ASSERT_FALSE(types.ok());
  EXPECT_EQ(types.status().code(), StatusCode::kBadInput);
}

// Entries that name files outside the session's folder, relative ones that climb
// out and absolute ones, need the user's consent; entries that only pass through a
// subfolder, or are absolute paths inside the folder, do not.
TEST(SessionFileTest, EntriesOutsideTheFolderNeedConsent) {
  const std::string dir = test::ScratchDir("");
  const std::string path = dir + "/trip.saccade";
  test::WriteFile(path, R"({"saccade_session": 1,
    "sources": {"events": "../../elsewhere/x.raw", "frames": "sub/../frames"},
    "gt": {"boxes": "sub/../../b.csv", "ttc": "gt/ttc.csv"},
    "rig": "rig.json", "annotations": "/data/boxes.csv"})");
  const auto refused = ReadSessionFile(path);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kBadInput);
  EXPECT_EQ(refused.status().message(),
            path + ": the session refers to files outside its folder " + dir +
                " (sources.events = ../../elsewhere/x.raw; gt.boxes = sub/../../b.csv; annotations = /data/boxes.csv); "
                "open it only if you trust where it came from (saccade-cli: --allow-outside-paths)");

  const auto allowed = ReadSessionFile(path, /*allow_outside_paths=*/true);
  ASSERT_TRUE(allowed.ok()) << allowed.status().ToString();
  EXPECT_EQ(allowed->outside_entries(),
            (std::vector<std::string>{"sources.events = ../../elsewhere/x.raw", "gt.boxes = sub/../../b.csv",
                                      "annotations = /data/boxes.csv"}));
  EXPECT_EQ(allowed->source("frames"), dir + "/frames");

  // The same folder's files, however written, are fine.
  test::WriteFile(dir + "/home.saccade", R"({"saccade_session": 1, "sources": {"events": "./a/../x.raw"}})");
  const auto home = ReadSessionFile(dir + "/home.saccade");
  ASSERT_TRUE(home.ok()) << home.status().ToString();
  EXPECT_TRUE(home->outside_entries().empty());
  test::WriteFile(dir + "/abs.saccade", R"({"saccade_session": 1, "sources": {"events": ")" + dir + R"(/x.raw"}})");
  const auto abs = ReadSessionFile(dir + "/abs.saccade");
  ASSERT_TRUE(abs.ok()) << abs.status().ToString();
  EXPECT_TRUE(abs->outside_entries().empty());
}

// "Save session as" in another folder: entries still name the same files
// (absolute once outside the new folder, relative inside it), and the view
// state goes along.
TEST(SessionFileTest, RelocatedSessionsNameTheSameFiles) {
  const std::string dir = test::ScratchDir("");
  SessionFile s;
  s.path = dir + "/a/session.saccade";
  s.folder = dir + "/a";
  s.sources = {{"events", "events.raw"}, {"frames", "rgb/frames"}};
  s.gt = {{"boxes", "gt/boxes.csv"}};
  s.rig = "rig.json";
  s.annotations = "/data/boxes.json";
  s.view = {{"playhead_us", 1500}};
  const SessionFile moved = RelocateSession(s, dir + "/b/c/copy.saccade");
  EXPECT_EQ(moved.folder, dir + "/b/c");
  EXPECT_EQ(moved.sources.at("events"), dir + "/a/events.raw");
  EXPECT_EQ(moved.source("frames"), dir + "/a/rgb/frames");
  EXPECT_EQ(moved.gt.at("boxes"), dir + "/a/gt/boxes.csv");
  EXPECT_EQ(moved.rig, dir + "/a/rig.json");
  // Outside the new folder: the entries ask for consent when the copy is opened.
  EXPECT_EQ(moved.outside_entries().size(), 5u);  // events, frames, boxes, rig, annotations
  // Saved into a parent folder, the same files are inside it: relative.
  const SessionFile up = RelocateSession(s, dir + "/up.saccade");
  EXPECT_EQ(up.sources.at("events"), "a/events.raw");
  EXPECT_EQ(up.rig, "a/rig.json");
  EXPECT_EQ(moved.annotations, "/data/boxes.json");
  EXPECT_EQ(moved.view["playhead_us"], 1500);
  // Written and read back from there, every entry resolves as before.
  std::filesystem::create_directories(moved.folder);
  ASSERT_TRUE(WriteSessionFile(moved.path, moved).ok());
  EXPECT_FALSE(ReadSessionFile(moved.path).ok());
  const auto back = ReadSessionFile(moved.path, /*allow_outside_paths=*/true);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->source("events"), s.source("events"));
  EXPECT_EQ(back->resolve(back->rig), s.resolve(s.rig));
  EXPECT_EQ(back->view, s.view);
  // An entry for a file in the session's own folder is just its name.
  EXPECT_EQ(s.entry_for(dir + "/a/x.raw"), "x.raw");
  EXPECT_EQ(s.entry_for(dir + "/a/sub/../y.raw"), "y.raw");
}

// Per-stream offsets are whole microseconds within a year; anything else names
// the entry (a float or an integer at the ends of int64 is never cast unchecked).
TEST(SessionFileTest, StreamOffsetsAreWholeMicrosecondsWithinAYear) {
  const std::string dir = test::ScratchDir("");
  const std::string path = dir + "/offsets.saccade";
  for (const char* bad : {"1.5", "-9223372036854775808", "18446744073709551615", "31536000000001", "\"5\""}) {
    test::WriteFile(path, std::string(R"({"saccade_session": 1, "sources": {"events": "x.raw"}, "offsets_us": {"frames": )") +
                              bad + "}}");
    const auto r = ReadSessionFile(path);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().message(),
              path + ": offsets_us.frames: expected whole microseconds within +-31536000000000") << bad;
  }
  test::WriteFile(path, R"({"saccade_session": 1, "sources": {"events": "x.raw"}, "offsets_us": {"frames": -2500}})");
  auto s = ReadSessionFile(path);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->offset_us("frames"), -2500);
  EXPECT_EQ(s->offset_us("imu"), 0);
  ASSERT_TRUE(WriteSessionFile(path, *s).ok());
  EXPECT_EQ(ReadSessionFile(path)->offsets_us, s->offsets_us);
}

}  // namespace
}  // namespace saccade

namespace saccade {
namespace {

// A session remembers how to read its events (the import dialog's choice for a
// headerless text file), and every opener applies it; a CLI flag still wins.
TEST(SessionFileTest, ReadOptionsAreKeptAndAppliedWhenTheEventsOpen) {
  const std::string dir = test::ScratchDir("session_read_options");
  // y, x, p, t in milliseconds: nothing in the values says that x and y are swapped.
  {
    std::ofstream f(dir + "/ev.csv");
    f << "5,7,1,1\n6,8,0,2\n9,3,1,3\n";
  }
  SessionFile s;
  s.sources["events"] = "ev.csv";
  s.read_options["events"] = {{"columns", "y,x,p,t"}, {"time_unit", "ms"}};
  ASSERT_TRUE(WriteSessionFile(dir + "/s.saccade", s).ok());
  auto back = ReadSessionFile(dir + "/s.saccade");
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->read_options.count("events"), 1u);
  EXPECT_EQ(back->read_options.at("events").at("columns"), "y,x,p,t");
  io::OpenOptions o;
  o.use_cache = false;
  auto rec = OpenEventInput(dir + "/s.saccade", o);
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  ASSERT_EQ((*rec)->events.size(), 3u);
  EXPECT_EQ((*rec)->events.span()[0], Event(1000, 7, 5, 1));
  // A flag given by the caller replaces the session's choice for that field only.
  o.read.time_unit = "us";
  rec = OpenEventInput(dir + "/s.saccade", o);
  ASSERT_TRUE(rec.ok());
  EXPECT_EQ((*rec)->events.span()[0], Event(1, 7, 5, 1));
  EXPECT_EQ(ChangedReadOptions(o.read), (nlohmann::json{{"time_unit", "us"}}));
  // A damaged entry names itself.
  std::ofstream(dir + "/bad.saccade") << R"({"saccade_session": 1, "sources": {"events": "ev.csv"},
    "read_options": {"events": {"columns": "a,b,c,d"}}})";
  auto bad = OpenEventInput(dir + "/bad.saccade", o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("read_options.events"), std::string::npos) << bad.status().message();
}

}  // namespace
}  // namespace saccade
