#include "engine/io/native_cache.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <utime.h>

#include <filesystem>
#include <cstddef>
#include <cstring>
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

TEST(CacheTest, ACacheWrittenPastThePageCacheIsTheSameFile) {
  // 300 k events: a body of many 8 MiB buffers written with O_DIRECT, then a tail.
  const std::string dir = test::ScratchDir("");
  const std::string src = MakeSource(dir, 300000);
  OpenOptions o;
  o.cache_dir = dir + "/direct";
  o.cache_past_page_cache = true;
  auto direct = OpenRecording(src, o);
  ASSERT_TRUE(direct.ok()) << direct.status().ToString();
  EXPECT_FALSE((*direct)->from_cache);
  auto buffered = test::OpenOrDie(src, {}, dir + "/buffered");
  ASSERT_TRUE(buffered);
  // Mapped again, its body checked against its checksum now.
  auto again = MapCache((*direct)->cache_path, nullptr, BodyCheck::kNow);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ((*again)->info.event_count, 300000u);
  EXPECT_EQ(test::ToVector((*again)->events.span()), test::ToVector(buffered->events.span()));
  std::ifstream a((*direct)->cache_path, std::ios::binary), b(buffered->cache_path, std::ios::binary);
  const std::string da((std::istreambuf_iterator<char>(a)), {}), db((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(da.size(), db.size());
  EXPECT_TRUE(da == db) << "the two caches differ";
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

  // One flipped bit inside the events (the header still intact) is caught by
  // the body checksum, and the cache is rebuilt.
  b.reset();
  {
    std::fstream f(cache, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(kCacheHeaderBytes + 25000 * sizeof(Event) + 2));
    f.put('\x01');
  }
  auto inner = MapCache(cache, nullptr);
  ASSERT_FALSE(inner.ok());
  EXPECT_NE(inner.status().message().find("contents checksum mismatch"), std::string::npos) << inner.status().message();
  // Re-opening the source maps the cache at once and checks its contents on a
  // thread beside the use: the damage is found, the cache deleted ...
  b = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->from_cache);
  ASSERT_TRUE(b->verification);
  const Status found = b->verification->wait();
  EXPECT_EQ(found.code(), StatusCode::kBadInput);
  EXPECT_NE(found.message().find("contents checksum mismatch"), std::string::npos) << found.message();
  EXPECT_FALSE(fs::exists(cache));
  // ... and the next open rebuilds it, whose check then passes.
  b.reset();
  b = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(b);
  EXPECT_FALSE(b->from_cache);
  EXPECT_TRUE(MapCache(cache, nullptr).ok());
  b.reset();
  b = test::OpenOrDie(src, {}, dir + "/cache");
  ASSERT_TRUE(b->from_cache);
  EXPECT_TRUE(b->verification->wait().ok());

  // A cache cut short (another process truncated it) is damaged too.
  b.reset();
  fs::resize_file(cache, fs::file_size(cache) / 2);
  auto cut = MapCache(cache, nullptr);
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.status().message().find("past the end"), std::string::npos) << cut.status().message();
}

TEST(CacheTest, StreamHashDoesNotDependOnHowTheStreamIsCut) {
  std::string data(1000, '\0');
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7 + 3);
  StreamHash64 whole;
  whole.update(data.data(), data.size());
  for (size_t cut : {1u, 7u, 31u, 32u, 33u, 500u, 999u}) {
    StreamHash64 parts;
    parts.update(data.data(), cut);
    parts.update(data.data() + cut, data.size() - cut);
    EXPECT_EQ(parts.digest(), whole.digest()) << cut;
  }
  // Any one changed byte, and the length, change it.
  for (size_t i : {0u, 31u, 32u, 998u, 999u}) {
    std::string d = data;
    d[i] ^= 1;
    StreamHash64 h;
    h.update(d.data(), d.size());
    EXPECT_NE(h.digest(), whole.digest()) << i;
  }
  StreamHash64 shorter;
  shorter.update(data.data(), data.size() - 1);
  EXPECT_NE(shorter.digest(), whole.digest());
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

// Found by fuzz-sxc: mapping checks the header, the index and the body checksum,
// not the order of every event, so a cache read as an input must check the
// events it hands on. The file here is crafted: its checksums are made to match.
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
  {
    const std::string bytes = test::ReadFile(cache);
    CacheHeader h;
    std::memcpy(&h, bytes.data(), sizeof h);
    StreamHash64 body;
    body.update(bytes.data() + kCacheHeaderBytes, bytes.size() - kCacheHeaderBytes);
    h.body_checksum = body.digest();
    h.header_checksum = Fnv1a64(&h, offsetof(CacheHeader, header_checksum));
    std::fstream f(cache, std::ios::in | std::ios::out | std::ios::binary);
    f.write(reinterpret_cast<const char*>(&h), sizeof h);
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
