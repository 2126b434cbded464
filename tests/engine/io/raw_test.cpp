// RAW decoding on synthetic streams with exact answers: each encoding, time
// wraps, triggers, header rules, and damage.
#include <gtest/gtest.h>

#include "engine/io/raw_decoders.h"
#include "engine/io/raw_header.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

using test::EncodeEvt2;
using test::EncodeEvt21;
using test::EncodeEvt3;
using test::RawFile;

// Events with runs of neighbours (so EVT3 vectors and EVT2.1 groups are used).
std::vector<Event> Clustered(size_t n, int w, int h, int64_t t0, int64_t t1, unsigned seed) {
  std::vector<Event> ev = test::RandomEvents(n, w, h, t0, t1, seed);
  for (size_t i = 1; i + 4 < ev.size(); i += 9) {
    for (int k = 1; k < 4 && ev[i].x + k < w; ++k) {
      ev[i + k] = ev[i];
      ev[i + k].x = static_cast<uint16_t>(ev[i].x + k);
    }
  }
  return ev;
}

TEST(RawTest, Evt2RoundTripIsExactIncludingTriggers) {
  const auto ev = test::RandomEvents(20000, 640, 480, 1000, 2'000'000, 1);
  std::vector<Trigger> tr(3);
  tr[0].t_us = 5000, tr[0].id = 2, tr[0].value = 1;
  tr[1].t_us = 700000, tr[1].id = 2, tr[1].value = 0;
  tr[2].t_us = 1999999, tr[2].id = 7, tr[2].value = 1;
  const std::string p = test::WriteScratchFile("a.raw", RawFile({"evt 2.0", "format EVT2;height=480;width=640"}, EncodeEvt2(ev, tr)));
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "evt2");
  EXPECT_EQ(test::ToVector(r->events.span()), ev);
  ASSERT_EQ(r->triggers.size(), 3u);
  EXPECT_EQ(r->triggers[1].t_us, 700000);
  EXPECT_EQ(r->triggers[1].value, 0);
  EXPECT_EQ(r->triggers[2].id, 7);
}

TEST(RawTest, Evt2TimeHighWrapsPast34Bits) {
  // 2^34 us is 4 h 46 min: events just before and after the wrap.
  const int64_t wrap = int64_t{1} << 34;
  std::vector<Event> ev = {Event(wrap - 200, 1, 1, 1), Event(wrap - 1, 2, 2, 0), Event(wrap + 5, 3, 3, 1),
                           Event(wrap + 100000, 4, 4, 1)};
  const std::string p = test::WriteScratchFile("w.raw", RawFile({"evt 2.0", "geometry 640x480"}, EncodeEvt2(ev)));
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), ev);
}

TEST(RawTest, Evt21BothWordOrdersRoundTrip) {
  const auto ev = Clustered(20000, 1280, 720, 0, 500000, 2);
  for (bool legacy : {false, true}) {
    const std::string fmt = std::string("format EVT21;") + (legacy ? "endianness=legacy;" : "") + "height=720;width=1280";
    const std::string p = test::WriteScratchFile(legacy ? "l.raw" : "n.raw", RawFile({fmt}, EncodeEvt21(ev, legacy)));
    auto r = test::OpenOrDie(p);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->info.format, legacy ? "evt21-legacy" : "evt21");
    // One word covers 32 pixels, emitted in x order: compare as sets per timestamp.
    ASSERT_EQ(r->events.size(), ev.size());
    auto a = test::ToVector(r->events.span()), b = ev;
    const auto key = [](const Event& e) { return std::make_tuple(e.t_us, e.y, e.polarity, e.x); };
    std::sort(a.begin(), a.end(), [&](const Event& l, const Event& m) { return key(l) < key(m); });
    std::sort(b.begin(), b.end(), [&](const Event& l, const Event& m) { return key(l) < key(m); });
    EXPECT_EQ(a, b);
  }
}

TEST(RawTest, Evt3RoundTripWithVectorsAnd24BitWrap) {
  // Spans 40 s, more than two 16.777 s wraps of the 24-bit time base.
  auto ev = Clustered(30000, 1280, 720, 16'000'000, 56'000'000, 3);
  std::vector<Trigger> tr(2);
  tr[0].t_us = 16'500'000, tr[0].id = 1, tr[0].value = 1;
  tr[1].t_us = 50'000'000, tr[1].id = 1, tr[1].value = 0;
  const std::string p = test::WriteScratchFile("e3.raw", RawFile({"evt 3.0"}, EncodeEvt3(ev, tr), /*end_line=*/false));
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "evt3");
  EXPECT_EQ(r->info.width, 1280);  // the EVT3 default with a warning
  ASSERT_FALSE(r->info.warnings.empty());
  EXPECT_NE(r->info.warnings[0].find("1280x720"), std::string::npos);
  EXPECT_EQ(test::ToVector(r->events.span()), ev);
  ASSERT_EQ(r->triggers.size(), 2u);
  EXPECT_EQ(r->triggers[1].t_us, 50'000'000);
}

TEST(RawTest, HeaderWithoutEndOrGeometryUsesDefaultsAndSizeOverrides) {
  const std::vector<Event> ev = {Event(100, 700, 500, 1)};
  const std::string p = test::WriteScratchFile("d.raw", RawFile({"evt 2.0", "serial_number 42"}, EncodeEvt2(ev), false));
  // EVT2 defaults to 640x480, and (700, 500) lies outside: a clear error with the byte offset.
  const Status st = test::OpenError(p);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("d.raw"), std::string::npos) << st.message();
  const size_t event_word = std::string("% evt 2.0\n% serial_number 42\n").size() + 4;  // after the TIME_HIGH
  EXPECT_NE(st.message().find("byte " + std::to_string(event_word)), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("640x480"), std::string::npos) << st.message();
  ReadOptions big;
  ASSERT_TRUE(big.set_size("1280x720").ok());
  auto r = test::OpenOrDie(p, big);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.width, 1280);
  EXPECT_EQ(r->events.size(), 1u);
  EXPECT_EQ(r->info.metadata.at("serial_number"), "42");
}

TEST(RawTest, ParsesHeaderKeysAsOpenEbDoes) {
  const std::string h = "% date 2024-01-02 10:00:00\n% format EVT3;height=720;width=1280\n% plugin_name  x   y\n% end\n\x01\x02";
  const RawHeader r = ParseRawHeader(reinterpret_cast<const uint8_t*>(h.data()), h.size());
  EXPECT_TRUE(r.has_end);
  EXPECT_EQ(r.encoding, RawEncoding::kEvt3);
  EXPECT_EQ(r.width, 1280);
  EXPECT_EQ(r.keys.at("date"), "2024-01-02 10:00:00");
  EXPECT_EQ(r.keys.at("plugin_name"), "x y");  // tokens re-joined with single spaces
  EXPECT_EQ(r.data_offset, h.size() - 2);
  // Without "% end" the header stops at the first line not starting with "% ".
  const std::string h2 = "% evt 2.0\n% geometry 304x240\nBINARY";
  const RawHeader r2 = ParseRawHeader(reinterpret_cast<const uint8_t*>(h2.data()), h2.size());
  EXPECT_FALSE(r2.has_end);
  EXPECT_EQ(r2.width, 304);
  EXPECT_EQ(r2.data_offset, h2.size() - 6);
}

TEST(RawTest, DamageIsReportedWithByteOffsetsAndSalvageKeepsThePrefix) {
  auto ev = test::RandomEvents(1000, 640, 480, 0, 100000, 4);
  std::vector<uint8_t> words = EncodeEvt2(ev);
  const size_t header_len = std::string("% evt 2.0\n% geometry 640x480\n% end\n").size();
  // Overwrite word 600 with an undefined type (0x3).
  const uint32_t garbage = 0x3ABCDEF0u;
  std::memcpy(words.data() + 600 * 4, &garbage, 4);
  const std::string p = test::WriteScratchFile("bad.raw", RawFile({"evt 2.0", "geometry 640x480"}, words));
  const Status st = test::OpenError(p);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("byte " + std::to_string(header_len + 600 * 4)), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("0x3"), std::string::npos) << st.message();
  ReadOptions salvage;
  salvage.salvage = true;
  auto r = test::OpenOrDie(p, salvage);
  ASSERT_TRUE(r);
  size_t cd_words_before = 0;  // CD words among the 600 good words
  for (size_t w = 0; w < 600; ++w) cd_words_before += (words[4 * w + 3] >> 4) <= 1;
  EXPECT_EQ(r->events.size(), cd_words_before);
  ASSERT_FALSE(r->info.warnings.empty());
  EXPECT_NE(r->info.warnings.back().find("salvaged"), std::string::npos);
  for (size_t i = 0; i < r->events.size(); ++i) ASSERT_EQ(r->events.span()[i], ev[i]);
}

TEST(RawTest, TruncatedWordAndTimeGoingBackwardsAreDamage) {
  auto words = EncodeEvt2({Event(100, 1, 1, 1), Event(200, 2, 2, 1)});
  words.push_back(0x11);  // one stray byte
  const Status trunc = test::OpenError(test::WriteScratchFile("t.raw", RawFile({"evt 2.0"}, words)));
  ASSERT_FALSE(trunc.ok());
  EXPECT_NE(trunc.message().find("truncated"), std::string::npos) << trunc.message();

  // EVT2: a TIME_HIGH that steps back (not a wrap) makes the next event older.
  std::vector<uint8_t> back = EncodeEvt2({Event(6400, 1, 1, 1)});
  const auto more = EncodeEvt2({Event(640, 1, 1, 1)});
  back.insert(back.end(), more.begin(), more.end());
  const Status bw = test::OpenError(test::WriteScratchFile("b.raw", RawFile({"evt 2.0"}, back)));
  ASSERT_FALSE(bw.ok());
  EXPECT_NE(bw.message().find("older"), std::string::npos) << bw.message();
}

TEST(RawTest, MissingEncodingKeySaysWhatToPass) {
  const std::string p = test::WriteScratchFile("noenc.raw", RawFile({"serial_number 1"}, EncodeEvt2({Event(1, 1, 1, 1)})));
  const Status st = test::OpenError(p);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("--format"), std::string::npos) << st.message();
  ReadOptions f;
  f.format = "evt2";
  auto r = test::OpenOrDie(p, f);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->events.size(), 1u);
}

}  // namespace
}  // namespace saccade::io
