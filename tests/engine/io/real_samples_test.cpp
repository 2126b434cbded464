// The real recordings decode to the independently known facts
// (../shared/data/real/README.md).
#include <gtest/gtest.h>

#include "engine/io/open.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

using test::RealData;

struct Facts {
  uint64_t count, on;
  int64_t t_first, t_last;
  uint64_t sum_x, sum_y;
  int max_x, max_y;
};

void ExpectFacts(const Recording& r, const Facts& f) {
  EXPECT_EQ(r.info.event_count, f.count);
  EXPECT_EQ(r.events.size(), f.count);
  EXPECT_EQ(r.info.on_events, f.on);
  EXPECT_EQ(r.info.t_first_us, f.t_first);
  EXPECT_EQ(r.info.t_last_us, f.t_last);
  uint64_t sx = 0, sy = 0, on = 0;
  int mx = 0, my = 0;
  int64_t prev = INT64_MIN;
  bool sorted = true;
  for (const Event& e : r.events.span()) {
    sx += e.x;
    sy += e.y;
    on += e.polarity;
    mx = std::max<int>(mx, e.x);
    my = std::max<int>(my, e.y);
    sorted &= e.t_us >= prev;
    prev = e.t_us;
  }
  EXPECT_TRUE(sorted);
  EXPECT_EQ(on, f.on);
  if (f.sum_x) {
    EXPECT_EQ(sx, f.sum_x);
  }
  if (f.sum_y) {
    EXPECT_EQ(sy, f.sum_y);
  }
  if (f.max_x >= 0) {
    EXPECT_EQ(mx, f.max_x);
  }
  if (f.max_y >= 0) {
    EXPECT_EQ(my, f.max_y);
  }
  EXPECT_LT(mx, r.info.width);
  EXPECT_LT(my, r.info.height);
}

TEST(RealSamplesTest, Evt3SampleMatchesTheFacts) {
  auto r = test::OpenOrDie(RealData("evt3_sample.raw"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "evt3");
  EXPECT_EQ(r->info.width, 1280);  // from the plugin / system ID: the header has no geometry
  EXPECT_EQ(r->info.height, 720);
  ExpectFacts(*r, {219596, 115532, 11718656, 11772513, 159113225, 85638051, 1279, 719});
  EXPECT_EQ(r->info.metadata.at("serial_number"), "00000307");
}

TEST(RealSamplesTest, Evt3SampleMatchesItsReferenceDecodeEventForEvent) {
  auto raw = test::OpenOrDie(RealData("evt3_sample.raw"));
  auto ref = test::OpenOrDie(RealData("evt3_sample.npy"));
  ASSERT_TRUE(raw && ref);
  ASSERT_EQ(raw->events.size(), ref->events.size());
  for (size_t i = 0; i < raw->events.size(); ++i)
    ASSERT_EQ(raw->events.span()[i], ref->events.span()[i]) << "event " << i;
}

TEST(RealSamplesTest, Evt2SampleMatchesTheFacts) {
  auto r = test::OpenOrDie(RealData("evt2_sample.raw"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "evt2");
  EXPECT_EQ(r->info.width, 640);
  EXPECT_EQ(r->info.height, 480);
  ExpectFacts(*r, {539481, 367855, 1317888, 1367888, 171811022, 110162026, -1, -1});
}

TEST(RealSamplesTest, DatSampleMatchesTheFacts) {
  auto r = test::OpenOrDie(RealData("sample_ncars.dat"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "dat");
  ExpectFacts(*r, {2009, 1350, 0, 99952, 0, 0, 77, 41});
  EXPECT_TRUE(r->info.geometry_from_data);
  EXPECT_EQ(r->info.width, 78);
  EXPECT_EQ(r->info.height, 42);
  ASSERT_FALSE(r->info.warnings.empty());
}

TEST(RealSamplesTest, Aedat4SampleYieldsEventAndImuStreams) {
  auto r = test::OpenOrDie(RealData("sample.aedat4"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.format, "aedat4");
  EXPECT_EQ(r->info.width, 320);
  EXPECT_EQ(r->info.height, 240);
  EXPECT_EQ(r->info.metadata.at("source"), "DVXplorer_DXB00010");
  EXPECT_EQ(r->info.metadata.at("aedat4_packets"), "0:59, 2:59");  // 59 event and 59 IMU packets
  EXPECT_GT(r->events.size(), 100000u);
  ASSERT_FALSE(r->imu.empty());
  // A resting camera: gravity dominates the accelerometer, rotation is slow.
  double g = 0;
  for (const auto& s : r->imu)
    g += std::sqrt(s.accel_m_s2[0] * s.accel_m_s2[0] + s.accel_m_s2[1] * s.accel_m_s2[1] +
                   s.accel_m_s2[2] * s.accel_m_s2[2]);
  EXPECT_NEAR(g / r->imu.size(), 9.8, 1.5);
  for (size_t i = 1; i < r->imu.size(); ++i) ASSERT_GE(r->imu[i].t_us, r->imu[i - 1].t_us);
  // The IMU stream overlaps the event stream in time.
  EXPECT_LT(r->imu.front().t_us, r->info.t_last_us);
  EXPECT_GT(r->imu.back().t_us, r->info.t_first_us);
  ASSERT_EQ(r->info.streams.size(), 2u);
  EXPECT_EQ(r->info.streams[1].name, "imu");
}

}  // namespace
}  // namespace saccade::io
