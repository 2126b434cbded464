#include "engine/io/frames.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "engine/io/hdf5_util.h"
#include "tests/support/aedat4_writer.h"
#include "tests/support/event_encoders.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

// A frame whose grey level encodes its index.
cv::Mat Frame(int i, int w = 64, int h = 48, int type = CV_8UC3) {
  cv::Mat m(h, w, type, cv::Scalar::all(20 + 10 * i));
  cv::rectangle(m, cv::Rect(4 * i % w, 8, 8, 8), cv::Scalar::all(255), -1);
  return m;
}

TEST(FramesTest, VideoTimestampsFromTheContainerAndRandomAccess) {
  const std::string p = test::ScratchDir("") + "/clip.mp4";
  {
    cv::VideoWriter w(p, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 20.0, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 10; ++i) w.write(Frame(i));
  }
  auto s = OpenFrames(p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ((*s)->kind(), "video");
  ASSERT_EQ((*s)->size(), 10u);
  EXPECT_EQ((*s)->width(), 64);
  for (size_t i = 0; i < 10; ++i) EXPECT_NEAR((*s)->timestamps()[i], i * 50000.0, 1.0) << i;  // 20 fps
  EXPECT_EQ((*s)->nearest(124000), 2u);
  EXPECT_EQ((*s)->nearest(126000), 3u);
  EXPECT_EQ((*s)->at_or_before(149999), 2u);
  auto f7 = (*s)->read(7);
  ASSERT_TRUE(f7.ok());
  EXPECT_NEAR(cv::mean(*f7)[0], cv::mean(Frame(7))[0], 5.0);  // lossy codec; frames differ by 10 levels
  auto f2 = (*s)->read(2);
  ASSERT_TRUE(f2.ok());
  EXPECT_NEAR(cv::mean(*f2)[0], cv::mean(Frame(2))[0], 5.0);
  EXPECT_FALSE((*s)->read(10).ok());
}

TEST(FramesTest, VideoWithSideFileTimestamps) {
  const std::string dir = test::ScratchDir("");
  const std::string p = dir + "/clip.avi";
  {
    cv::VideoWriter w(p, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 4; ++i) w.write(Frame(i));
  }
  test::WriteFile(dir + "/t.txt", "1000000\n1033000\n1067000\n1100000\n");
  FrameOptions o;
  o.timestamps = dir + "/t.txt";
  auto s = OpenFrames(p, o);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ((*s)->timestamps(), (std::vector<int64_t>{1000000, 1033000, 1067000, 1100000}));
}

TEST(FramesTest, ImageFolderWithImagesTxtInSeconds) {
  const std::string dir = test::ScratchDir("");
  std::filesystem::create_directories(dir + "/images");
  std::ofstream list(dir + "/images.txt");
  for (int i = 0; i < 3; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "images/frame_%08d.png", i);
    ASSERT_TRUE(cv::imwrite(dir + "/" + name, Frame(i, 32, 24, CV_8UC1)));
    list << (0.5 + 0.025 * i) << " " << name << "\n";
  }
  list.close();
  auto s = OpenFrames(dir);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ((*s)->kind(), "images");
  EXPECT_EQ((*s)->timestamps(), (std::vector<int64_t>{500000, 525000, 550000}));
  auto f = (*s)->read(1);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(cv::norm(*f, Frame(1, 32, 24, CV_8UC1), cv::NORM_INF), 0.0);  // PNG is lossless
  // A missing image is reported with its path.
  std::filesystem::remove(dir + "/images/frame_00000002.png");
  auto bad = (*s)->read(2);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("frame_00000002.png"), std::string::npos);
}

TEST(FramesTest, FolderWithoutTimestampsSaysWhatItNeeds) {
  const std::string dir = test::ScratchDir("");
  auto s = OpenFrames(dir);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("images.txt"), std::string::npos);
}

TEST(FramesTest, Aedat4FramesAndZstdEvents) {
  test::Aedat4Content c;
  c.compression = 3;  // zstd
  c.event_packets = {{Event(100, 1, 2, 1), Event(150, 3, 4, 0)}, {Event(200, 345, 259, 1)}};
  c.frames = {{1000, Frame(0, 346, 260, CV_8UC1)}, {41000, Frame(1, 346, 260, CV_8UC1)}};
  io::ImuSample s;
  s.t_us = 120;
  s.accel_m_s2[2] = 9.80665f;
  s.gyro_rad_s[0] = 0.5f;
  c.imu_packets = {{s}};
  const std::string p = test::ScratchDir("") + "/synthetic.aedat4";
  test::WriteFile(p, test::BuildAedat4(c));
  auto frames = OpenFrames(p);
  ASSERT_TRUE(frames.ok()) << frames.status().ToString();
  EXPECT_EQ((*frames)->kind(), "aedat4");
  EXPECT_EQ((*frames)->timestamps(), (std::vector<int64_t>{1000, 41000}));
  auto f1 = (*frames)->read(1);
  ASSERT_TRUE(f1.ok());
  EXPECT_EQ(cv::norm(*f1, Frame(1, 346, 260, CV_8UC1), cv::NORM_INF), 0.0);
}

TEST(FramesTest, Hdf5ImagesLikeM3ed) {
  h5::SilenceErrors();
  const std::string p = test::ScratchDir("") + "/ovc.h5";
  {
    h5::Handle f(H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    h5::Handle g(H5Gcreate2(f.get(), "/ovc", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    h5::Handle g2(H5Gcreate2(f.get(), "/ovc/left", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    std::vector<uint8_t> data;
    for (int i = 0; i < 3; ++i) {
      const cv::Mat m = Frame(i, 40, 30, CV_8UC1);
      data.insert(data.end(), m.data, m.data + m.total());
    }
    const hsize_t dims[3] = {3, 30, 40};
    h5::Handle sp(H5Screate_simple(3, dims, nullptr));
    h5::Handle ds(H5Dcreate2(f.get(), "/ovc/left/data", H5T_NATIVE_UINT8, sp.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Dwrite(ds.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
    const int64_t ts[3] = {10, 20, 30};
    const hsize_t n = 3;
    h5::Handle tsp(H5Screate_simple(1, &n, nullptr));
    h5::Handle tds(H5Dcreate2(f.get(), "/ovc/ts", H5T_NATIVE_INT64, tsp.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Dwrite(tds.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, ts);
  }
  auto s = OpenFrames(p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ((*s)->timestamps(), (std::vector<int64_t>{10, 20, 30}));
  auto f = (*s)->read(2);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(cv::norm(*f, Frame(2, 40, 30, CV_8UC1), cv::NORM_INF), 0.0);
}

// A frame file declaring 100000 x 100000 images (chunked, so it stores nothing) is
// refused before a frame is allocated from it.
TEST(FramesTest, Hdf5FramesLargerThanTheLimitAreRefused) {
  h5::SilenceErrors();
  const std::string p = test::ScratchDir("") + "/huge.h5";
  {
    h5::Handle f(H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    h5::Handle g(H5Gcreate2(f.get(), "/frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    const hsize_t dims[3] = {1, 100000, 100000}, chunk[3] = {1, 64, 64};
    h5::Handle sp(H5Screate_simple(3, dims, nullptr));
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 3, chunk);
    h5::Handle ds(H5Dcreate2(f.get(), "/frames/data", H5T_NATIVE_UINT8, sp.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    const double ts = 0;
    const hsize_t n = 1;
    h5::Handle tsp(H5Screate_simple(1, &n, nullptr));
    h5::Handle tds(H5Dcreate2(f.get(), "/frames/t", H5T_NATIVE_DOUBLE, tsp.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Dwrite(tds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &ts);
  }
  auto s = OpenFrames(p);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kBadInput);
  EXPECT_NE(s.status().message().find("declares frames of 100000x100000; at most 8192x8192"), std::string::npos)
      << s.status().message();
}

TEST(FramesTest, DepthInMetres) {
  cv::Mat raw(2, 2, CV_16UC1, cv::Scalar(1500));
  auto m = DepthMeters(raw, 0.001);
  ASSERT_TRUE(m.ok());
  EXPECT_FLOAT_EQ(m->at<float>(1, 1), 1.5f);
  EXPECT_FALSE(DepthMeters(cv::Mat(2, 2, CV_8UC3), 0.001).ok());
}

}  // namespace
}  // namespace saccade::io
