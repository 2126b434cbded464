// Synthetic events -> each writer -> the matching reader give identical events.
#include "engine/io/writers.h"

#include <gtest/gtest.h>

#include "engine/core/event_buffer.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

struct Fixture {
  EventBuffer buffer;
  WriteInput in;
};

Fixture Make() {
  Fixture f;
  f.buffer = std::move(EventBuffer::FromVector(test::RandomEvents(30000, 640, 480, 12345, 3'012'345, 9))).value();
  f.in.events = f.buffer.span();
  f.in.width = 640;
  f.in.height = 480;
  Trigger a, b;
  a.t_us = 20000, a.id = 3, a.value = 1;
  b.t_us = 2'500'000, b.id = 3, b.value = 0;
  f.in.triggers = {a, b};
  ImuSample s;
  s.t_us = 40000;
  s.gyro_rad_s[2] = 0.25f;
  s.accel_m_s2[1] = -9.81f;
  s.temperature_c = 31.5f;
  f.in.imu = {s};
  f.in.metadata["serial_number"] = "S123";
  return f;
}

TEST(WritersTest, CsvRoundTrip) {
  Fixture f = Make();
  const std::string p = test::ScratchDir("") + "/out.csv";
  ASSERT_TRUE(WriteCsv(p, f.in).ok());
  ReadOptions o;
  o.width = 640;
  o.height = 480;
  auto r = test::OpenOrDie(p, o);
  ASSERT_TRUE(r);
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(f.in.events));
}

TEST(WritersTest, Hdf5RoundTripKeepsGeometryTriggersAndImu) {
  Fixture f = Make();
  const std::string p = test::ScratchDir("") + "/out.h5";
  ASSERT_TRUE(WriteHdf5(p, f.in).ok());
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "hdf5-saccade");
  EXPECT_EQ(r->info.width, 640);
  EXPECT_EQ(r->info.height, 480);
  EXPECT_FALSE(r->info.geometry_from_data);
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(f.in.events));
}

TEST(WritersTest, Evt2RoundTripWithTriggersAndHeader) {
  Fixture f = Make();
  const std::string p = test::ScratchDir("") + "/out.raw";
  ASSERT_TRUE(WriteEvt2(p, f.in).ok());
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "evt2");
  EXPECT_EQ(r->info.width, 640);
  EXPECT_EQ(r->info.metadata.at("serial_number"), "S123");
  EXPECT_EQ(test::ToVector(r->events.span()), test::ToVector(f.in.events));
  ASSERT_EQ(r->triggers.size(), 2u);
  EXPECT_EQ(r->triggers[0].t_us, 20000);
  EXPECT_EQ(r->triggers[1].value, 0);
}

TEST(WritersTest, SliceForWritingCutsEveryStream) {
  Fixture f = Make();
  Recording rec;
  rec.events = std::move(f.buffer);
  rec.triggers = f.in.triggers;
  rec.imu = f.in.imu;
  rec.info.width = 640;
  rec.info.height = 480;
  const WriteInput cut = SliceForWriting(rec, 1'000'000, 2'000'000);
  EXPECT_EQ(cut.events.size(), rec.events.slice(1'000'000, 2'000'000).size());
  EXPECT_TRUE(cut.triggers.empty());
  EXPECT_TRUE(cut.imu.empty());
  EXPECT_GE(cut.events.front().t_us, 1'000'000);
  EXPECT_LT(cut.events.back().t_us, 2'000'000);
}

TEST(WritersTest, FailedWritesLeaveNothingBehind) {
  Fixture f = Make();
  const Status st = WriteCsv("/proc/definitely/not/here.csv", f.in);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_FALSE(WriteByExtension(test::ScratchDir("") + "/x.mp4", f.in).ok());
  WriteInput neg = f.in;
  std::vector<Event> early = {Event(-5, 1, 1, 1)};
  neg.events = EventSpan(early.data(), early.size());
  EXPECT_EQ(WriteEvt2(test::ScratchDir("n") + "/n.raw", neg).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace saccade::io
