#include "engine/io/native_cache.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <utime.h>

#include <filesystem>
#include <fstream>

#include "engine/io/reader.h"
#include "engine/io/writers.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

namespace fs = std::filesystem;

std::string MakeSource(const std::string& dir, size_t n = 50000) {
  const auto ev = test::RandomEvents(n, 640, 480, 0, 2'000'000, 11);
  const std::string p = dir + "/rec.raw";
  test::WriteFile(p, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2(ev)));
  return p;
}

TEST(CacheTest, FirstOpenWritesTheCacheAndTheSecondMapsIt) {
  const std::string dir = test::ScratchDir("");
  const std::string src = MakeSource(dir);
  auto first = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(first);
  EXPECT_FALSE(first->from_cache);
  ASSERT_TRUE(fs::exists(first->cache_path));
  EXPECT_EQ(fs::path(first->cache_path).extension(), ".sxc");
  auto second = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(second);
  EXPECT_TRUE(second->from_cache);
  EXPECT_TRUE(second->events.is_mapped());
  EXPECT_EQ(second->info.format, "evt2");
  EXPECT_EQ(second->info.event_count, 50000u);
  EXPECT_EQ(test::ToVector(second->events.span()), test::ToVector(first->events.span()));
  EXPECT_EQ(second->events.slice(500000, 600000).size(), first->events.slice(500000, 600000).size());
  // No temporary files are left in the cache folder.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir + "/cache")) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(CacheTest, ChangedSourceOrOptionsRebuild) {
  const std::string dir = test::ScratchDir("");
  const std::string src = MakeSource(dir);
  auto a = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(a);
  // Rewrite the source with fewer events and a new mtime.
  const auto ev = test::RandomEvents(1000, 640, 480, 0, 1000, 12);
  test::WriteFile(src, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2(ev)));
  struct utimbuf times {1000000000, 1000000000};
  utime(src.c_str(), &times);
  auto b = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(b);
  EXPECT_FALSE(b->from_cache);
  EXPECT_EQ(b->events.size(), 1000u);
  // Other reading options give another cache entry.
  ReadOptions big;
  big.width = 1280;
  big.height = 720;
  auto c = test::OpenOrDie(src, big, dir + "/cache");
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->from_cache);
  EXPECT_EQ(c->info.width, 1280);
  EXPECT_NE(c->cache_path, b->cache_path);
}

TEST(CacheTest, DamagedCacheIsDetectedAndRebuilt) {
  const std::string dir = test::ScratchDir("");
  const std::string src = MakeSource(dir);
  auto a = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(a);
  const std::string cache = a->cache_path;
  a.reset();
  {
    std::fstream f(cache, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(60);  // inside the header: the checksum no longer matches
    f.put('\x7f');
  }
  auto direct = MapCache(cache, nullptr);
  ASSERT_FALSE(direct.ok());
  EXPECT_EQ(direct.status().code(), StatusCode::kBadInput);
  EXPECT_NE(direct.status().message().find("checksum"), std::string::npos) << direct.status().message();
  auto b = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(b);
  EXPECT_FALSE(b->from_cache);
  EXPECT_EQ(b->events.size(), 50000u);

  // A cache cut short (another process truncated it) is damaged too.
  b.reset();
  fs::resize_file(cache, fs::file_size(cache) / 2);
  auto cut = MapCache(cache, nullptr);
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.status().message().find("past the end"), std::string::npos) << cut.status().message();
}

TEST(CacheTest, UnwritableCacheFolderFallsBackToMemory) {
  const std::string dir = test::ScratchDir("");
  const std::string src = MakeSource(dir, 1000);
  // A regular file where the cache folder should be: nothing can be created under it.
  test::WriteFile(dir + "/blocked", "x");
  auto r = test::OpenOrDie(src, {}, dir + "/blocked/cache");
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->events.is_mapped());
  EXPECT_EQ(r->events.size(), 1000u);
}

TEST(CacheTest, CacheFileOpensAsAnInputOfItsOwn) {
  const std::string dir = test::ScratchDir("");
  const std::string src = MakeSource(dir, 3000);
  auto a = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(a);
  auto b = test::OpenOrDie(a->cache_path);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->info.format, "evt2");
  EXPECT_EQ(b->events.size(), 3000u);
  // Converting the cache itself works through the registry's reader.
  const std::string csv = dir + "/c.csv";
  ASSERT_TRUE(WriteCsv(csv, SliceForWriting(*b, INT64_MIN, INT64_MAX)).ok());
  auto c = test::OpenOrDie(csv);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->events.size(), 3000u);
}

// Found by fuzz-sxc: mapping checks the header and the index, not every event, so
// a cache read as an input must check the events it hands on.
TEST(CacheTest, CacheReadAsAnInputRejectsEventsOutOfOrderWithTheirByte) {
  const std::string dir = test::ScratchDir("");
  const std::string src = MakeSource(dir, 3000);
  auto a = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(a);
  const std::string cache = a->cache_path;
  const EventSpan ev = a->events.span();
  size_t k = 1000;
  while (ev[k].t_us == ev[k + 1].t_us) ++k;
  const Event first = ev[k], second = ev[k + 1];
  a.reset();
  {
    std::fstream f(cache, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(kCacheHeaderBytes + k * sizeof(Event)));
    f.write(reinterpret_cast<const char*>(&second), sizeof(Event));
    f.write(reinterpret_cast<const char*>(&first), sizeof(Event));
  }
  ReadOptions opts;
  opts.format = "sxc";
  auto reader = CreateReader(cache, opts);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  MemorySink sink;
  const Status st = (*reader)->decode(sink, Progress());
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  const std::string byte = "event " + std::to_string(k + 1) + " at byte " +
                           std::to_string(kCacheHeaderBytes + (k + 1) * sizeof(Event)) + " goes back in time";
  EXPECT_NE(st.message().find(byte), std::string::npos) << st.message();

  opts.salvage = true;
  auto salvaged = CreateReader(cache, opts);
  ASSERT_TRUE(salvaged.ok());
  MemorySink kept;
  ASSERT_TRUE((*salvaged)->decode(kept, Progress()).ok());
  EXPECT_EQ(kept.events.size(), k + 1);
  EXPECT_FALSE((*salvaged)->info().warnings.empty());
}

}  // namespace
}  // namespace saccade::io
