#include "engine/io/sensors.h"

#include <fstream>
#include <gtest/gtest.h>

#include <limits>

#include "engine/io/boxes.h"
#include "engine/io/npy.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/aedat4_writer.h"
#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

TEST(SensorsTest, ImuCsvRoundTripAndAliases) {
  std::vector<ImuSample> in(3);
  for (int i = 0; i < 3; ++i) {
    in[i].t_us = 5000 * i;
    in[i].gyro_rad_s[0] = 0.1f * i;
    in[i].accel_m_s2[2] = 9.81f;
    in[i].temperature_c = 30.0f;
  }
  const std::string p = test::ScratchDir("") + "/imu.csv";
  ASSERT_TRUE(WriteImuCsv(p, in).ok());
  auto out = ReadImuCsv(p);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_EQ(out->size(), 3u);
  EXPECT_EQ((*out)[2].t_us, 10000);
  EXPECT_FLOAT_EQ((*out)[2].gyro_rad_s[0], 0.2f);
  EXPECT_FLOAT_EQ((*out)[1].accel_m_s2[2], 9.81f);
  // Another tool's naming, time in seconds.
  const std::string q = test::ScratchDir("") + "/imu2.csv";
  test::WriteFile(q, "timestamp,wx,wy,wz,ax,ay,az\n0.001,1,2,3,4,5,6\n0.002,1,2,3,4,5,6\n");
  auto o2 = ReadImuCsv(q);
  ASSERT_TRUE(o2.ok()) << o2.status().ToString();
  EXPECT_EQ((*o2)[1].t_us, 2000);
  EXPECT_FLOAT_EQ((*o2)[0].accel_m_s2[1], 5.0f);
  // Missing columns and bad cells are named.
  test::WriteFile(q, "t,gx,gy\n1,2,3\n");
  auto bad = ReadImuCsv(q);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("gyro_z"), std::string::npos) << bad.status().message();
  test::WriteFile(q, "t,gx,gy,gz,ax,ay,az\n1,2,3,4,5,six,7\n");
  auto cell = ReadImuCsv(q);
  ASSERT_FALSE(cell.ok());
  EXPECT_NE(cell.status().message().find("line 2"), std::string::npos) << cell.status().message();
}

TEST(SensorsTest, OdometryCsvAndEventCameraDatasetGroundTruth) {
  std::vector<OdometrySample> in(2);
  in[1].t_us = 66666;
  in[1].position_m = {1, 2, 3};
  in[1].orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  in[1].velocity_m_s = {0.5, 0, 0};
  in[1].has_velocity = true;
  const std::string p = test::ScratchDir("") + "/odom.csv";
  ASSERT_TRUE(WriteOdometryCsv(p, in).ok());
  auto out = ReadOdometryCsv(p);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_EQ(out->size(), 2u);
  EXPECT_EQ((*out)[1].t_us, 66666);
  EXPECT_TRUE((*out)[1].position_m.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_NEAR((*out)[1].orientation.angularDistance(in[1].orientation), 0.0, 1e-9);
  EXPECT_TRUE((*out)[1].has_velocity);
  // groundtruth.txt: "t px py pz qx qy qz qw", t in seconds, no header.
  const std::string g = test::ScratchDir("") + "/groundtruth.txt";
  test::WriteFile(g, "1.000 0.1 0.2 0.3 0 0 0 1\n1.010 0.2 0.2 0.3 0 0 0 1\n");
  auto gt = ReadOdometryCsv(g);
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  EXPECT_EQ((*gt)[1].t_us, 1010000);
  EXPECT_FALSE((*gt)[1].has_velocity);
}

TEST(BoxesTest, CsvAndNpyRoundTrips) {
  std::vector<Box> in(2);
  in[0].t_us = 1000, in[0].track_id = 4, in[0].label = "2", in[0].x = 10, in[0].y = 20, in[0].w = 30, in[0].h = 40;
  in[0].score = 0.5, in[0].camera = "event";
  in[1] = in[0];
  in[1].t_us = 2000, in[1].x = 11.5;
  const std::string dir = test::ScratchDir("");
  ASSERT_TRUE(WriteBoxesCsv(dir + "/b.csv", in).ok());
  auto csv = ReadBoxes(dir + "/b.csv");
  ASSERT_TRUE(csv.ok()) << csv.status().ToString();
  ASSERT_EQ(csv->size(), 2u);
  EXPECT_EQ((*csv)[1].t_us, 2000);
  EXPECT_DOUBLE_EQ((*csv)[1].x, 11.5);
  EXPECT_EQ((*csv)[0].camera, "event");
  ASSERT_TRUE(WriteBoxesNpy(dir + "/b_bbox.npy", in).ok());
  EXPECT_EQ(test::ReadFile(dir + "/b_bbox.npy").size() % 8, 0u);
  auto npy = ReadBoxes(dir + "/b_bbox.npy");
  ASSERT_TRUE(npy.ok()) << npy.status().ToString();
  ASSERT_EQ(npy->size(), 2u);
  EXPECT_EQ((*npy)[0].track_id, 4);
  EXPECT_EQ((*npy)[0].label, "2");
  EXPECT_FLOAT_EQ(static_cast<float>((*npy)[1].x), 11.5f);
  EXPECT_FLOAT_EQ(static_cast<float>((*npy)[0].score), 0.5f);
}

TEST(BoxesTest, FloatColumnsReadAsIntegersSaturateOrAreRefused) {
  // A float class or track column far out of int64's range saturates; a float time
  // that is not finite is refused with its row (a fuzzer found the undefined cast).
  const auto file = [](float t, float cls) {
    std::string s = FormatNpyHeader({{"t", "<f4"}, {"x", "<f4"}, {"y", "<f4"}, {"w", "<f4"}, {"h", "<f4"},
                                     {"class_id", "<f4"}, {"track_id", "<f4"}}, 1);
    for (float v : {t, 1.f, 2.f, 3.f, 4.f, cls, -1e30f}) s.append(reinterpret_cast<const char*>(&v), 4);
    return s;
  };
  const std::string dir = test::ScratchDir("float_ints");
  test::WriteFile(dir + "/a_bbox.npy", file(1000.f, 1e30f));
  auto a = ReadBoxes(dir + "/a_bbox.npy");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ((*a)[0].t_us, 1000);
  EXPECT_EQ((*a)[0].label, std::to_string(std::numeric_limits<int64_t>::max()));
  EXPECT_EQ((*a)[0].track_id, std::numeric_limits<int64_t>::min());
  test::WriteFile(dir + "/b_bbox.npy", file(std::numeric_limits<float>::quiet_NaN(), 1.f));
  auto b = ReadBoxes(dir + "/b_bbox.npy");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("row 0: time is not a finite number"), std::string::npos)
      << b.status().ToString();
}

TEST(BoxesTest, VisibilityColumnOnlyWhenNeededAndChecked) {
  std::vector<Box> in(2);
  in[0].t_us = 0, in[0].label = "car", in[0].w = 10, in[0].h = 10;
  in[1] = in[0];
  const std::string dir = test::ScratchDir("visibility");
  ASSERT_TRUE(WriteBoxesCsv(dir + "/a.csv", in).ok());
  EXPECT_EQ(test::ReadFile(dir + "/a.csv").substr(0, 40), "t_us,track_id,class,x,y,w,h,score,camera");
  in[1].visibility = 0.25;
  ASSERT_TRUE(WriteBoxesCsv(dir + "/b.csv", in).ok());
  auto b = ReadBoxesCsv(dir + "/b.csv");
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ((*b)[0].visibility, 1.0);
  EXPECT_EQ((*b)[1].visibility, 0.25);
  std::ofstream(dir + "/c.csv") << "t_us,track_id,class,x,y,w,h,score,camera,visibility\n0,1,car,0,0,5,5,1,event,1.5\n";
  auto c = ReadBoxesCsv(dir + "/c.csv");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("line 2: visibility outside [0, 1]"), std::string::npos) << c.status().message();
}

TEST(Aedat4SyntheticTest, ZstdEventsImuUnitsAndDamage) {
  test::Aedat4Content c;
  c.compression = 3;
  c.width = 640;
  c.height = 480;
  c.event_packets = {{Event(10, 1, 2, 1), Event(11, 3, 4, 0)}, {Event(20, 639, 479, 1)}};
  ImuSample s;
  s.t_us = 12;
  s.accel_m_s2[2] = 9.80665f;
  s.gyro_rad_s[1] = 1.0f;
  c.imu_packets = {{s}};
  const std::string p = test::ScratchDir("") + "/z.aedat4";
  const std::string bytes = test::BuildAedat4(c);
  test::WriteFile(p, bytes);
  auto r = test::OpenOrDie(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->info.metadata.at("compression"), "zstd");
  const std::vector<Event> want = {Event(10, 1, 2, 1), Event(11, 3, 4, 0), Event(20, 639, 479, 1)};
  EXPECT_EQ(test::ToVector(r->events.span()), want);
  ASSERT_EQ(r->imu.size(), 1u);
  EXPECT_NEAR(r->imu[0].accel_m_s2[2], 9.80665, 1e-4);  // g -> m/s^2
  EXPECT_NEAR(r->imu[0].gyro_rad_s[1], 1.0, 1e-5);      // deg/s -> rad/s

  // Truncated in the middle of the last packet.
  const std::string cut = test::ScratchDir("") + "/cut.aedat4";
  test::WriteFile(cut, bytes.substr(0, bytes.size() - 5));
  const Status st = test::OpenError(cut);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("truncated"), std::string::npos) << st.message();
  ReadOptions salvage;
  salvage.salvage = true;
  auto part = test::OpenOrDie(cut, salvage);
  ASSERT_TRUE(part);
  EXPECT_EQ(part->events.size(), 2u);  // the second event packet was the last one
  EXPECT_EQ(part->imu.size(), 1u);

  // A corrupt compressed body.
  std::string bad = bytes;
  bad[bad.size() / 2] ^= 0x5A;
  bad[bad.size() / 2 + 1] ^= 0x5A;
  const std::string badp = test::ScratchDir("") + "/bad.aedat4";
  test::WriteFile(badp, bad);
  EXPECT_FALSE(test::OpenError(badp).ok());
}

}  // namespace
}  // namespace saccade::io

namespace saccade::io {
namespace {

TEST(BoxesTest, BoxesNearPicksTheNearestTimeAndCamera) {
  std::vector<Box> all(4);
  all[0].t_us = 1000, all[0].camera = "event", all[0].track_id = 1;
  all[1].t_us = 1000, all[1].camera = "rgb", all[1].track_id = 1;
  all[2].t_us = 2000, all[2].camera = "event", all[2].track_id = 2;
  all[3].t_us = 2000, all[3].camera = "", all[3].track_id = 3;  // no camera: matches both
  auto near = BoxesNear(all, 1700, "event");
  ASSERT_EQ(near.size(), 2u);
  EXPECT_EQ(near[0].track_id, 2);
  EXPECT_EQ(near[1].track_id, 3);
  EXPECT_EQ(BoxesNear(all, 1200, "rgb").size(), 1u);
  EXPECT_TRUE(BoxesNear(all, 100000, "event").empty());  // beyond the 20 ms tolerance
}

}  // namespace
}  // namespace saccade::io
