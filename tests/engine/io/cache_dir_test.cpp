// The cache folder: abandoned temporaries, the size limit and LRU eviction.
#include "engine/io/cache_dir.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "engine/io/native_cache.h"
#include "tests/engine/io/io_test_util.h"
#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade::io {
namespace {

namespace fs = std::filesystem;

std::string MakeRaw(const std::string& path, size_t n, uint64_t seed) {
  const auto ev = test::RandomEvents(n, 640, 480, 0, 1'000'000, seed);
  test::WriteFile(path, test::RawFile({"evt 2.0", "geometry 640x480"}, test::EncodeEvt2(ev)));
  return path;
}

// Sets a file's modification time to `s` seconds since the epoch.
void SetMtime(const std::string& path, int64_t s) {
  struct timespec ts[2] = {{static_cast<time_t>(s), 0}, {static_cast<time_t>(s), 0}};
  ASSERT_EQ(::utimensat(AT_FDCWD, path.c_str(), ts, 0), 0);
}

TEST(CacheDirTest, AbandonedTemporaryIsRemovedAtTheNextOpenAndAWrittenOneIsNot) {
  const std::string dir = test::ScratchDir("");
  const std::string cache = dir + "/cache";
  fs::create_directories(cache);
  // What a first open killed with -9 leaves: a temporary nobody holds.
  const std::string abandoned = cache + "/0123456789abcdef-old.raw.sxc.tmp.999999";
  test::WriteFile(abandoned, std::string(100000, 'x'));
  // A temporary a live writer holds (flock), as a concurrent first open.
  const std::string live = cache + "/fedcba9876543210-busy.raw.sxc.tmp.1";
  test::WriteFile(live, std::string(1000, 'y'));
  const int fd = ::open(live.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);

  auto listing = ListCache(cache);
  ASSERT_TRUE(listing.ok());
  EXPECT_EQ(listing->temporaries, 2u);
  EXPECT_EQ(listing->temporary_bytes, 101000u);

  const std::string src = MakeRaw(dir + "/a.raw", 2000, 1);
  auto rec = test::OpenOrDie(src, {}, cache);
  ASSERT_TRUE(rec);
  EXPECT_FALSE(fs::exists(abandoned));
  EXPECT_TRUE(fs::exists(live));
  ::close(fd);  // the writer is gone now
  EXPECT_EQ(RemoveAbandonedTemporaries(cache), 1000u);
  EXPECT_FALSE(fs::exists(live));
}

TEST(CacheDirTest, TheFolderStaysUnderItsLimitEvictingTheLeastRecentlyUsed) {
  const std::string dir = test::ScratchDir("");
  const std::string cache = dir + "/cache";
  std::vector<std::string> caches;
  for (int i = 0; i < 3; ++i) {
    auto rec = test::OpenOrDie(MakeRaw(dir + "/r" + std::to_string(i) + ".raw", 20000, 10 + i), {}, cache);
    ASSERT_TRUE(rec);
    caches.push_back(rec->cache_path);
  }
  const uint64_t one = fs::file_size(caches[0]);
  // Use order: r1 long ago, r0 a while ago, r2 recently.
  SetMtime(caches[1], 1'000'000);
  SetMtime(caches[0], 2'000'000);
  SetMtime(caches[2], 3'000'000);
  auto listing = ListCache(cache);
  ASSERT_TRUE(listing.ok());
  ASSERT_EQ(listing->entries.size(), 3u);
  EXPECT_EQ(listing->entries.front().path, caches[1]);
  EXPECT_EQ(listing->entries.front().events, 20000u);
  EXPECT_NE(listing->entries.front().source.find("r1.raw"), std::string::npos);

  // Reopening r1 makes it the most recent; a limit one byte below the three
  // caches then evicts r0 (now the least recently used) and keeps the rest.
  ASSERT_TRUE(test::OpenOrDie(dir + "/r1.raw", {}, cache));
  ASSERT_TRUE(SetCacheSizeLimit(cache, 3 * one + one / 2).ok());
  EXPECT_EQ(CacheSizeLimit(cache).origin, "settings");
  auto r = PruneCache(cache, listing->total_bytes - 1);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->removed, 1u);
  EXPECT_FALSE(fs::exists(caches[0]));
  EXPECT_TRUE(fs::exists(caches[1]));
  EXPECT_TRUE(fs::exists(caches[2]));

  // A new cache that takes the folder over the stored limit evicts the oldest, never itself.
  ASSERT_TRUE(SetCacheSizeLimit(cache, one + one / 2).ok());
  auto fresh = test::OpenOrDie(MakeRaw(dir + "/r3.raw", 20000, 20), {}, cache);
  ASSERT_TRUE(fresh);
  EXPECT_TRUE(fs::exists(fresh->cache_path));
  listing = ListCache(cache);
  ASSERT_TRUE(listing.ok());
  EXPECT_EQ(listing->entries.size(), 1u);
  EXPECT_LE(listing->total_bytes, one + one / 2);

  auto cleared = ClearCache(cache);
  ASSERT_TRUE(cleared.ok());
  EXPECT_EQ(cleared->removed, 1u);
  EXPECT_EQ(ListCache(cache)->entries.size(), 0u);
  ASSERT_TRUE(SetCacheSizeLimit(cache, 0).ok());
  EXPECT_EQ(CacheSizeLimit(cache).origin, "default");
  EXPECT_GE(CacheSizeLimit(cache).bytes, uint64_t{1} << 30);
}

TEST(CacheDirTest, TheEnvironmentOverridesTheStoredLimit) {
  const std::string cache = test::ScratchDir("") + "/cache";
  ASSERT_TRUE(SetCacheSizeLimit(cache, 5u << 20).ok());
  ::setenv("SACCADE_CACHE_MAX_SIZE", "2G", 1);
  const CacheLimit l = CacheSizeLimit(cache);
  ::unsetenv("SACCADE_CACHE_MAX_SIZE");
  EXPECT_EQ(l.bytes, uint64_t{2} << 30);
  EXPECT_EQ(l.origin, "environment");
  EXPECT_EQ(CacheSizeLimit(cache).bytes, 5u << 20);
}

TEST(CacheDirTest, ByteSizesParseAndPrint) {
  EXPECT_EQ(ParseByteSize("123").value(), 123u);
  EXPECT_EQ(ParseByteSize("20G").value(), uint64_t{20} << 30);
  EXPECT_EQ(ParseByteSize("500 MB").value(), uint64_t{500} << 20);
  EXPECT_EQ(ParseByteSize("1.5GiB").value(), uint64_t{3} << 29);
  EXPECT_EQ(ParseByteSize("4k").value(), 4096u);
  EXPECT_FALSE(ParseByteSize("").ok());
  EXPECT_FALSE(ParseByteSize("12Q").ok());
  EXPECT_FALSE(ParseByteSize("G").ok());
  EXPECT_EQ(FormatByteSize(512), "512 B");
  EXPECT_EQ(FormatByteSize(uint64_t{3} << 29), "1.5 GiB");
}

}  // namespace
}  // namespace saccade::io
