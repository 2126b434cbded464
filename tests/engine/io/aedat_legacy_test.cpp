// jAER AEDAT 2.0 and cAER AEDAT 3.1: the six real DVS128 poses decode to the facts
// of ../shared/data/README.md; generated DAVIS 2.0 and 3.1 files round-trip; damage
// is reported with its byte offset.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "engine/io/open.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/aedat_legacy_writer.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

struct PoseFacts {
  const char* file;
  uint64_t count;
  int64_t t_first, t_last;
  uint64_t bit0, sum_raw_x, sum_raw_y;
};

// ../shared/data/README.md, dvs128_blink (raw x, y = the address fields before mirroring).
const PoseFacts kPoses[] = {
    {"calibration_1.aedat", 182988, 153751326, 154314228, 55501, 11257062, 11631310},
    {"calibration_2.aedat", 263463, 164420655, 164991518, 78898, 19398778, 13936917},
    {"calibration_3.aedat", 366123, 182779543, 183355522, 110624, 24888412, 21347670},
    {"calibration_22.aedat", 106922, 345475839, 346042704, 34080, 7734967, 5095305},
    {"calibration_23.aedat", 76732, 359009566, 359578148, 23560, 6134397, 3166366},
    {"calibration_24.aedat", 107425, 368588845, 369165689, 33182, 9877408, 2023091},
};

std::string WriteFile(const std::string& name, const std::string& bytes) {
  const std::string path = test::ScratchDir("aedat_legacy") + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::vector<Event> RandomEvents(size_t n, int w, int h, int64_t t0, int64_t step, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Event> ev;
  int64_t t = t0;
  for (size_t i = 0; i < n; ++i) {
    t += rng() % step;
    ev.emplace_back(t, static_cast<uint16_t>(rng() % w), static_cast<uint16_t>(rng() % h), static_cast<int8_t>(rng() & 1));
  }
  return ev;
}

TEST(AedatLegacyTest, TheSixRealDvs128PosesMatchTheFacts) {
  for (const PoseFacts& f : kPoses) {
    SCOPED_TRACE(f.file);
    auto r = test::OpenOrDie(test::RealData(std::string("dvs128_blink/") + f.file));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->info.format, "aedat2");
    EXPECT_EQ(r->info.width, 128);
    EXPECT_EQ(r->info.height, 128);
    EXPECT_EQ(r->info.metadata.at("address_layout"), "dvs128");
    EXPECT_EQ(r->events.size(), f.count);
    EXPECT_EQ(r->info.t_first_us, f.t_first);
    EXPECT_EQ(r->info.t_last_us, f.t_last);
    EXPECT_EQ(r->info.on_events, f.bit0);  // bit 0 set = ON
    EXPECT_TRUE(r->triggers.empty());      // no special events
    // Saccade's x = 127 - raw x (jAER's mirror), y = 127 - raw y (jAER's y is bottom-up).
    uint64_t sx = 0, sy = 0;
    int64_t prev = INT64_MIN;
    for (const Event& e : r->events.span()) {
      sx += 127u - e.x;
      sy += 127u - e.y;
      ASSERT_GE(e.t_us, prev);
      prev = e.t_us;
    }
    EXPECT_EQ(sx, f.sum_raw_x);
    EXPECT_EQ(sy, f.sum_raw_y);
  }
}

TEST(AedatLegacyTest, ARealPoseComesBackFromTheNativeCacheUnchanged) {
  const std::string cache = test::ScratchDir("aedat_legacy_cache");
  const std::string path = test::RealData("dvs128_blink/calibration_23.aedat");
  auto first = test::OpenOrDie(path, {}, cache);
  auto second = test::OpenOrDie(path, {}, cache);
  ASSERT_TRUE(first && second);
  EXPECT_FALSE(first->from_cache);
  EXPECT_TRUE(second->from_cache);
  EXPECT_EQ(second->info.format, "aedat2");
  EXPECT_EQ(test::ToVector(first->events.span()), test::ToVector(second->events.span()));
}

TEST(AedatLegacyTest, Dvs128WrittenInItsRawLayoutRoundTrips) {
  const auto ev = RandomEvents(5000, 128, 128, 1000, 40, 7);
  auto r = test::OpenOrDie(WriteFile("dvs128.aedat", test::BuildAedat2Dvs128(ev)));
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), ev);
}

TEST(AedatLegacyTest, DavisAedat2RoundTripsAndCountsApsAndImuWords) {
  test::Aedat2DavisContent c;
  c.events = RandomEvents(3000, 240, 180, 5000, 30, 11);
  c.external_us = {5000, 40000, 80000};
  c.aps_samples_per_event = 2;
  c.imu_words_per_event = 1;
  auto r = test::OpenOrDie(WriteFile("davis240.aedat", test::BuildAedat2Davis(c)));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.width, 240);
  EXPECT_EQ(r->info.height, 180);
  EXPECT_EQ(r->info.metadata.at("chip"), "DAVIS240C");
  EXPECT_EQ(r->info.metadata.at("aps_samples_skipped"), "6000");
  EXPECT_EQ(r->info.metadata.at("imu_words_skipped"), "3000");
  EXPECT_EQ(test::ToVector(r->events.span()), c.events);
  ASSERT_EQ(r->triggers.size(), 3u);
  EXPECT_EQ(r->triggers[1].t_us, 40000);
}

TEST(AedatLegacyTest, DavisWithoutChipClassNeedsTheSize) {
  test::Aedat2DavisContent c;
  c.chip = "";
  c.height = 260;
  c.events = RandomEvents(200, 346, 260, 0, 30, 3);
  const std::string path = WriteFile("davis346_nochip.aedat", test::BuildAedat2Davis(c));
  const Status st = test::OpenError(path);
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("--size"), std::string::npos) << st.ToString();
  ReadOptions ro;
  ASSERT_TRUE(ro.set_size("346x260").ok());
  auto r = test::OpenOrDie(path, ro);
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), c.events);
}

TEST(AedatLegacyTest, Aedat31RoundTripsPolarityImuSpecialAndOverflow) {
  test::Aedat3Content c;
  // The second packet crosses 2^31 us: its events carry the overflow count.
  c.polarity_packets.push_back(RandomEvents(2000, 346, 260, 100, 50, 5));
  c.polarity_packets.push_back(RandomEvents(2000, 346, 260, (int64_t{1} << 31) - 40000, 50, 6));
  c.invalid_per_packet = 3;
  c.frame_packets = 2;
  io::ImuSample m;
  m.t_us = 500;
  m.accel_m_s2[2] = 9.80665f;
  m.gyro_rad_s[0] = 0.5f;
  m.temperature_c = 31.5f;
  c.imu_packets.push_back({m});
  io::Trigger rise, fall;
  rise.t_us = 700, rise.value = 1;
  fall.t_us = 900, fall.value = 0;
  c.triggers = {rise, fall};
  auto r = test::OpenOrDie(WriteFile("davis346.aedat", test::BuildAedat31(c)));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "aedat3");
  EXPECT_EQ(r->info.width, 346);
  EXPECT_EQ(r->info.height, 260);
  std::vector<Event> all = c.polarity_packets[0];
  all.insert(all.end(), c.polarity_packets[1].begin(), c.polarity_packets[1].end());
  EXPECT_EQ(test::ToVector(r->events.span()), all);
  EXPECT_GT(r->events.span()[all.size() - 1].t_us, int64_t{1} << 31);
  EXPECT_EQ(r->info.metadata.at("frames_skipped"), "2");
  EXPECT_EQ(r->info.metadata.at("invalid_events_skipped"), "9");  // 3 per packet, the second one split in two
  ASSERT_EQ(r->imu.size(), 1u);
  EXPECT_NEAR(r->imu[0].accel_m_s2[2], 9.80665f, 1e-4);
  EXPECT_NEAR(r->imu[0].gyro_rad_s[0], 0.5f, 1e-6);
  EXPECT_FLOAT_EQ(r->imu[0].temperature_c, 31.5f);
  ASSERT_EQ(r->triggers.size(), 2u);
  EXPECT_EQ(r->triggers[0].value, 1);
  EXPECT_EQ(r->triggers[1].value, 0);
  EXPECT_EQ(r->triggers[1].t_us, 900);
}

TEST(AedatLegacyTest, DamageNamesTheByteOffset) {
  test::Aedat3Content c;
  c.polarity_packets.push_back(RandomEvents(100, 346, 260, 100, 50, 8));
  const std::string bytes = test::BuildAedat31(c);
  const size_t header = bytes.find("#!END-HEADER\r\n") + 14;
  // Truncated inside the events of the packet.
  Status st = test::OpenError(WriteFile("cut.aedat", bytes.substr(0, bytes.size() - 5)));
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("byte " + std::to_string(header)), std::string::npos) << st.ToString();
  // With salvage, what came before the damage is kept.
  std::string two = bytes + bytes.substr(header, 20);
  ReadOptions salvage;
  salvage.salvage = true;
  auto r = test::OpenOrDie(WriteFile("two.aedat", two), salvage);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->events.size(), 100u);
  EXPECT_FALSE(r->info.warnings.empty());
  // AEDAT 2.0: time running backwards.
  auto ev = RandomEvents(10, 128, 128, 1000, 40, 9);
  ev[6].t_us = ev[5].t_us - 100;
  const std::string v2 = test::BuildAedat2Dvs128(ev);
  const size_t data = v2.size() - 8 * ev.size();
  st = test::OpenError(WriteFile("backwards.aedat", v2));
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("byte " + std::to_string(data + 48)), std::string::npos) << st.ToString();
}

TEST(AedatLegacyTest, AnEmptyStartTimeLineIsNoError) {
  // Found by fuzzing: "#Start-Time:" with nothing after it.
  const std::string bytes = "#!AER-DAT3.1\r\n#Start-Time:\r\n#!END-HEADER\r\n";
  auto r = test::OpenOrDie(WriteFile("empty_start.aedat", bytes), [] {
    ReadOptions o;
    o.width = 346, o.height = 260;
    return o;
  }());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->events.size(), 0u);
}

}  // namespace
}  // namespace saccade::io
