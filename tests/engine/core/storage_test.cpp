// EventStore (growth without copying) and AtomicFile's background writing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/atomic_file.h"
#include "engine/core/event_buffer.h"
#include "engine/core/event_store.h"
#include "engine/core/media.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

TEST(EventStoreTest, GrowsKeepingEveryEventAndMoves) {
  EventStore s;
  EXPECT_TRUE(s.empty());
  std::vector<Event> batch;
  for (int i = 0; i < 1000; ++i) batch.emplace_back(i, static_cast<uint16_t>(i % 640), static_cast<uint16_t>(i % 480), i % 2);
  for (int k = 0; k < 300; ++k) s.append(batch.data(), batch.size());  // 300 k events: many doublings
  s.push_back(Event(7, 1, 2, 1));
  ASSERT_EQ(s.size(), 300001u);
  EXPECT_GE(s.capacity(), s.size());
  for (size_t k = 0; k < 300; k += 37) EXPECT_EQ(s[k * 1000 + 999], batch[999]);
  EXPECT_EQ(s.back(), Event(7, 1, 2, 1));
  EventStore moved(std::move(s));
  EXPECT_EQ(moved.size(), 300001u);
  EXPECT_EQ(s.size(), 0u);  // NOLINT: the moved-from store is empty
  EventStore assigned;
  assigned = std::move(moved);
  EXPECT_EQ(assigned[0], batch[0]);
}

TEST(EventStoreTest, BulkAppendStopsAtTheFirstEventOutOfOrderKeepingTheOnesBefore) {
  EventBuffer b;
  std::vector<Event> ev = {Event(1, 0, 0, 0), Event(2, 0, 0, 0), Event(1, 0, 0, 0), Event(3, 0, 0, 0)};
  const Status st = b.append(ev.data(), ev.size());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("event 2 at t=1"), std::string::npos) << st.message();
  EXPECT_EQ(b.size(), 2u);
  EXPECT_EQ(b.slice(0, 10).size(), 2u);
}

std::string Slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(AtomicFileTest, BackgroundWritingKeepsTheOrder) {
  const std::string p = test::ScratchDir("") + "/bg.bin";
  std::string expect;
  AtomicFile::Options o;
  o.background = true;
  o.durable = false;
  {
    AtomicFile f(p, o);
    ASSERT_TRUE(f.open().ok());
    // 40 MiB in pieces of every size, through write() and through space().
    uint32_t v = 1;
    for (int i = 0; i < 5000; ++i) {
      std::string piece(static_cast<size_t>((i * 7919) % 9000 + 1), static_cast<char>('a' + i % 26));
      ASSERT_TRUE(f.write(piece).ok());
      expect += piece;
      auto room = f.space(100);
      ASSERT_TRUE(room.ok());
      char* at = *room;
      const int k = std::snprintf(at, 100, "<%u>", v++);
      ASSERT_TRUE(f.commit_space(static_cast<size_t>(k)).ok());
      expect.append(at, static_cast<size_t>(k));
    }
    ASSERT_TRUE(f.write_at(0, "HEAD", 4).ok());
    expect.replace(0, 4, "HEAD");
    EXPECT_FALSE(std::filesystem::exists(p));  // not before commit
    ASSERT_TRUE(f.commit().ok());
  }
  EXPECT_EQ(Slurp(p), expect);
}

TEST(AtomicFileTest, PastThePageCacheAWholeBlockFileTakesAHeaderPatch) {
  // Whole 4 KiB blocks to the end, so that O_DIRECT (where the scratch file system
  // allows it) is still on when the header, from unaligned memory, goes in.
  const std::string p = test::ScratchDir("") + "/direct.bin";
  AtomicFile::Options o;
  o.background = true;
  o.durable = false;
  o.direct = true;
  std::string expect;
  {
    AtomicFile f(p, o);
    ASSERT_TRUE(f.open().ok());
    for (int i = 0; i < 7; ++i) {
      std::string piece(size_t{3} << 20, static_cast<char>('a' + i));
      ASSERT_TRUE(f.write(piece).ok());
      expect += piece;
    }
    ASSERT_EQ(expect.size() % 4096, 0u);
    const char header[] = "xHEADER";
    ASSERT_TRUE(f.write_at(1, header + 1, 6).ok());
    expect.replace(1, 6, "HEADER");
    ASSERT_TRUE(f.commit().ok());
  }
  EXPECT_EQ(Slurp(p), expect);
}

TEST(AtomicFileTest, AnAbandonedBackgroundFileLeavesNothing) {
  const std::string dir = test::ScratchDir("");
  {
    AtomicFile::Options o;
    o.background = true;
    AtomicFile f(dir + "/gone.bin", o);
    ASSERT_TRUE(f.open().ok());
    ASSERT_TRUE(f.write(std::string(20 << 20, 'z')).ok());
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(MediaTest, ImagesGoThroughTheModule) {
  ASSERT_TRUE(media::Available().ok()) << media::Available().message();
  cv::Mat img(12, 20, CV_8UC3, cv::Scalar(10, 20, 30));
  const std::string p = test::ScratchDir("") + "/m.png";
  ASSERT_TRUE(media::WriteImage(p, img).ok());
  auto back = media::ReadImage(p);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->cols, 20);
  EXPECT_EQ(back->at<cv::Vec3b>(3, 4), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(media::ReadImage(p + ".none").status().code(), StatusCode::kNotFound);
  const Status bad = media::WriteImage(test::ScratchDir("") + "/x.unknownext", img);
  EXPECT_EQ(bad.code(), StatusCode::kIoError);
  // A failed write says why: here the folder is missing.
  const std::string missing = test::ScratchDir("") + "/no_such_folder/m.png";
  const Status nowhere = media::WriteImage(missing, img);
  EXPECT_EQ(nowhere.code(), StatusCode::kIoError);
  EXPECT_NE(nowhere.message().find("no_such_folder does not exist"), std::string::npos) << nowhere.message();
}

}  // namespace
}  // namespace saccade
