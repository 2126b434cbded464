#include <gtest/gtest.h>

#include <cstring>

#include "engine/io/text_columns.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

TEST(TextTest, EventCameraDatasetSecondsAndSpaces) {
  const std::string p = test::WriteScratchFile("events.txt", "0.000000 10 20 1\n0.003811 11 21 0\n1.5 239 179 1\n");
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "txt");
  EXPECT_EQ(r->info.metadata.at("time_unit"), "s");
  const std::vector<Event> want = {Event(0, 10, 20, 1), Event(3811, 11, 21, 0), Event(1500000, 239, 179, 1)};
  EXPECT_EQ(test::ToVector(r->events.span()), want);
  EXPECT_TRUE(r->info.geometry_from_data);
  EXPECT_EQ(r->info.width, 240);
  EXPECT_EQ(r->info.height, 180);
}

// A common export with no header: x, y as sub-pixel floats, polarity as 1.0 / 0.0,
// time in microseconds as a float. The order comes from the values.
TEST(TextTest, HeaderlessFloatColumnsAreGuessedFromTheValues) {
  std::string text;
  double t = 134811951.0;
  for (int i = 0; i < 300; ++i) {
    t += (i * 7) % 23;
    char line[96];
    std::snprintf(line, sizeof line, "%.3f,%.3f,%.1f,%.1f\n", 10.25 + (i * 37) % 300, 5.5 + (i * 11) % 200,
                  i % 3 == 0 ? 1.0 : 0.0, t);
    text += line;
  }
  const std::string p = test::WriteScratchFile("xypt_floats.csv", text);
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.metadata.at("columns"), "x,y,p,t");
  EXPECT_EQ(r->info.metadata.at("time_unit"), "us");  // whole numbers written as floats
  EXPECT_EQ(r->info.metadata.at("columns_guess").rfind("certain", 0), 0u) << r->info.metadata.at("columns_guess");
  ASSERT_EQ(r->events.size(), 300u);
  EXPECT_EQ(r->events.span()[0], Event(134811951, 10, 6, 1));  // 10.25 -> 10, 5.5 -> 6
  EXPECT_EQ(r->events.span()[299].t_us, static_cast<int64_t>(t));

  // Polarity as 1 / -1, time in scientific notation, y first: a sensor size tells x from y.
  text.clear();
  t = 965954590;
  for (int i = 0; i < 300; ++i) {
    t += (i * 5) % 17;
    char line[96];
    std::snprintf(line, sizeof line, "%.9e %d %d %d\n", t, 20 + (i * 13) % 600, i % 2 ? 1 : -1, 3 + (i * 7) % 300);
    text += line;
  }
  const std::string q = test::WriteScratchFile("typx.txt", text);
  ReadOptions o;
  o.width = 320;  // x < 320 only in the last column
  o.height = 640;
  auto s = test::OpenOrDie(q, o);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->info.metadata.at("columns"), "t,y,p,x");
  EXPECT_EQ(s->info.metadata.at("time_unit"), "us");
  EXPECT_EQ(s->events.span()[0], Event(965954590, 3, 20, 0));

  // The Event Camera Dataset's "t x y p" stays as it is.
  const std::string e = test::WriteScratchFile("ecd.txt", "0.000000 10 20 1\n0.003811 11 19 0\n0.004 12 18 1\n");
  auto u = test::OpenOrDie(e);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->info.metadata.at("columns"), "t,x,y,p");
  EXPECT_EQ(u->info.metadata.at("time_unit"), "s");
}

TEST(TextTest, GuessSaysWhenItIsNotCertainAndThePreviewShowsTheFile) {
  // Two columns never decrease and two take two values: the order is a guess.
  const std::string p = test::WriteScratchFile("ambiguous.csv", "1,0,5,100\n1,1,6,100\n0,1,7,100\n");
  const char* text = "1,0,5,100\n1,1,6,100\n0,1,7,100\n";
  const ColumnGuess g = GuessTextColumns(text, text + std::strlen(text), ',', 0, 0);
  EXPECT_FALSE(g.certain) << g.why;
  auto prev = PreviewTextFile(p, ReadOptions());
  ASSERT_TRUE(prev.ok()) << prev.status().message();
  EXPECT_EQ(prev->lines.size(), 3u);
  ASSERT_EQ(prev->fields.size(), 3u);
  EXPECT_EQ(prev->fields[0].size(), 4u);
  EXPECT_EQ(prev->separator, ',');
  EXPECT_FALSE(prev->header);
  EXPECT_FALSE(prev->guess.certain);
  EXPECT_EQ(prev->guess.columns, g.columns);
}

TEST(TextTest, Paper001EpochHeaderIsMicroseconds) {
  const std::string p = test::WriteScratchFile("ev.csv", "epoch,x,y,polarity\n1700000000000000,5,6,1\n1700000000000100,7,8,0\n");
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.metadata.at("time_unit"), "us");
  ASSERT_EQ(r->events.size(), 2u);
  EXPECT_EQ(r->events.span()[1], Event(1700000000000100, 7, 8, 0));
}

TEST(TextTest, HeaderGivesTheColumnOrderAndUnit) {
  const std::string p = test::WriteScratchFile("h.csv", "x,y,p,t_ms\n3,4,1,1.5\n5,6,-1,2.25\n");
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.metadata.at("columns"), "x,y,p,t");
  EXPECT_EQ(r->info.metadata.at("time_unit"), "ms");
  const std::vector<Event> want = {Event(1500, 3, 4, 1), Event(2250, 5, 6, 0)};  // -1 is OFF
  EXPECT_EQ(test::ToVector(r->events.span()), want);
}

TEST(TextTest, ColumnsOptionTabsAndTimeUnitFlag) {
  const std::string p = test::WriteScratchFile("tab.tsv", "7\t8\t1\t100\n9\t10\t0\t250\n");
  ReadOptions o;
  o.columns = "x,y,p,t";
  o.time_unit = "ms";
  auto r = test::OpenOrDie(p, o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.metadata.at("separator"), "tab");
  const std::vector<Event> want = {Event(100000, 7, 8, 1), Event(250000, 9, 10, 0)};
  EXPECT_EQ(test::ToVector(r->events.span()), want);
}

TEST(TextTest, FloatPixelsAreRoundedAndSubpixelKept) {
  const std::string p = test::WriteScratchFile("f.csv", "t,x,y,p\n10,3.4,5.6,1\n20,100.5,0.49,0\n");
  ReadOptions o;
  o.subpixel = true;
  auto r = test::OpenOrDie(p, o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->events.span()[0], Event(10, 3, 6, 1));
  EXPECT_EQ(r->events.span()[1].x, 101);  // lround: half away from zero
  EXPECT_EQ(r->events.span()[1].y, 0);
  ASSERT_EQ(r->subpixel_xy.size(), 4u);
  EXPECT_FLOAT_EQ(r->subpixel_xy[0], 3.4f);
  EXPECT_FLOAT_EQ(r->subpixel_xy[3], 0.49f);
}

TEST(TextTest, CommentsBlankLinesAndCrLf) {
  const std::string p = test::WriteScratchFile("c.csv", "# exported\r\n\r\nt,x,y,p\r\n1,2,3,1\r\n% note\r\n4,5,6,0\r\n");
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->events.size(), 2u);
  EXPECT_EQ(r->events.span()[1], Event(4, 5, 6, 0));
}

TEST(TextTest, BadLinesNameTheLineNumber) {
  const std::string p = test::WriteScratchFile("bad.csv", "t,x,y,p\n1,2,3,1\n2,2,oops,1\n3,1,1,1\n");
  const Status st = test::OpenError(p);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("bad.csv: line 3"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("oops"), std::string::npos) << st.message();

  const Status unsorted = test::OpenError(test::WriteScratchFile("u.csv", "5,1,1,1\n4,1,1,1\n"));
  ASSERT_FALSE(unsorted.ok());
  EXPECT_NE(unsorted.message().find("line 2"), std::string::npos) << unsorted.message();
  EXPECT_NE(unsorted.message().find("time-sorted"), std::string::npos);
  EXPECT_NE(unsorted.message().find("was a guess: pass --columns"), std::string::npos) << unsorted.message();

  const Status fields = test::OpenError(test::WriteScratchFile("few.csv", "1,2,3\n"));
  ASSERT_FALSE(fields.ok());
  EXPECT_NE(fields.message().find("expected 4 fields"), std::string::npos) << fields.message();

  const Status header = test::OpenError(test::WriteScratchFile("hdr.csv", "a,b,c,d\n1,2,3,4\n"));
  ASSERT_FALSE(header.ok());
  EXPECT_NE(header.message().find("--columns"), std::string::npos) << header.message();

  ReadOptions salvage;
  salvage.salvage = true;
  auto r = test::OpenOrDie(p, salvage);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->events.size(), 1u);
}

// Found by fuzz-csv: a header naming a column twice puts p in the fifth field, and
// four-field lines then went through the four-field fast parser past its array.
TEST(TextTest, HeaderWithAFifthColumnNeedsFiveFieldsPerLine) {
  const Status st = test::OpenError(test::WriteScratchFile("dup.csv", "t,t,x,y,p\n0,25,8,0\n"));
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("dup.csv: line 2: expected 5 fields, found 4"), std::string::npos) << st.message();

  auto r = test::OpenOrDie(test::WriteScratchFile("extra.csv", "t,extra,x,y,p\n10,99,1,2,1\n20,98,3,4,0\n"));
  ASSERT_TRUE(r);
  const std::vector<Event> want = {Event(10, 1, 2, 1), Event(20, 3, 4, 0)};
  EXPECT_EQ(test::ToVector(r->events.span()), want);
}

// Found by fuzz-csv: the fast parser's integer overflowed (UBSan) on 19 or more digits.
TEST(TextTest, TooLongIntegersAreAnErrorNotAnOverflow) {
  const Status st = test::OpenError(test::WriteScratchFile("long.csv", "t,x,y,p\n1,2,3,1\n99999999999999999999999,2,3,1\n"));
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("long.csv: line 3"), std::string::npos) << st.message();

  auto r = test::OpenOrDie(test::WriteScratchFile("long_ok.csv", "t,x,y,p\n1000000000000000000,2,3,1\n"));  // 19 digits fit
  ASSERT_TRUE(r);
  EXPECT_EQ(r->events.span()[0].t_us, 1000000000000000000);
}

TEST(TextTest, ColumnsOptionIsValidated) {
  ReadOptions o;
  o.columns = "t,x,x,p";
  EXPECT_FALSE(o.Check().ok());
  o.columns = "t,x,y";
  EXPECT_FALSE(o.Check().ok());
  o.columns = "p,t,y,x";
  EXPECT_TRUE(o.Check().ok());
}

}  // namespace
}  // namespace saccade::io
