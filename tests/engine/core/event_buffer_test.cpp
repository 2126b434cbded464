#include "engine/core/event_buffer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

TEST(EventBufferTest, AppendRejectsOutOfOrderNamingIndexAndTimestamps) {
  EventBuffer b;
  ASSERT_TRUE(b.append(Event(100, 0, 0, 1)).ok());
  ASSERT_TRUE(b.append(Event(250, 1, 0, 1)).ok());
  ASSERT_TRUE(b.append(Event(250, 2, 0, 0)).ok());  // equal timestamps are fine
  const Status st = b.append(Event(249, 3, 0, 0));
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("event 3"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("t=249"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("t=250"), std::string::npos) << st.message();
  EXPECT_EQ(b.size(), 3u);  // the rejected event was not stored
}

TEST(EventBufferTest, FromVectorRejectsUnsortedInput) {
  auto r = EventBuffer::FromVector({Event(5, 0, 0, 0), Event(9, 0, 0, 0), Event(7, 0, 0, 0)});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("event 2 at t=7"), std::string::npos) << r.status().message();
}

TEST(EventBufferTest, AppendAndFromVectorBuildTheSameIndex) {
  const auto ev = test::RandomEvents(30000, 640, 480, 123456, 223456, 7);
  EventBuffer a;
  ASSERT_TRUE(a.append(ev.data(), ev.size()).ok());
  auto b = EventBuffer::FromVector(ev);
  ASSERT_TRUE(b.ok());
  const MsIndexView ia = a.index(), ib = b->index();
  ASSERT_EQ(ia.bins, ib.bins);
  EXPECT_EQ(ia.base_us, 123000);
  EXPECT_EQ(ia.base_us, ib.base_us);
  for (uint64_t k = 0; k < ia.bins; ++k) ASSERT_EQ(ia.first[k], ib.first[k]) << k;
  uint64_t total = 0;
  for (uint64_t k = 0; k < ia.bins; ++k) total += a.events_in_bin(k);
  EXPECT_EQ(total, ev.size());
}

TEST(EventBufferTest, IndexHasEntriesForEmptyMilliseconds) {
  EventBuffer b;
  ASSERT_TRUE(b.append(Event(0, 0, 0, 0)).ok());
  ASSERT_TRUE(b.append(Event(5500, 0, 0, 0)).ok());
  EXPECT_EQ(b.index().bins, 6u);
  EXPECT_EQ(b.events_in_bin(0), 1u);
  EXPECT_EQ(b.events_in_bin(3), 0u);
  EXPECT_EQ(b.events_in_bin(5), 1u);
  EXPECT_EQ(b.slice(1000, 5000).size(), 0u);
  EXPECT_EQ(b.slice(5000, 6000).size(), 1u);
}

TEST(EventBufferTest, MapsEventsAndIndexFromAFileWithoutCopying) {
  const auto ev = test::RandomEvents(5000, 320, 240, 1000, 51000, 8);
  auto heap = EventBuffer::FromVector(ev);
  ASSERT_TRUE(heap.ok());
  const MsIndexView ix = heap->index();
  const std::string path = test::ScratchDir("") + "/mapped.bin";
  {
    std::ofstream f(path, std::ios::binary);
    const uint64_t header[2] = {0x1234, 0x5678};  // 16 bytes of something before the events
    f.write(reinterpret_cast<const char*>(header), sizeof(header));
    f.write(reinterpret_cast<const char*>(ev.data()), ev.size() * sizeof(Event));
    f.write(reinterpret_cast<const char*>(ix.first), ix.bins * sizeof(uint64_t));
  }
  auto file = MappedFile::Open(path);
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  auto mapped = EventBuffer::Map(*file, 16, ev.size(), 16 + ev.size() * sizeof(Event), ix.bins, ix.base_us);
  ASSERT_TRUE(mapped.ok()) << mapped.status().ToString();
  EXPECT_TRUE(mapped->is_mapped());
  EXPECT_EQ(mapped->data(), reinterpret_cast<const Event*>((*file)->data() + 16));
  ASSERT_EQ(mapped->size(), ev.size());
  for (int64_t t0 = 0; t0 < 52000; t0 += 3100)
    EXPECT_EQ(mapped->slice(t0, t0 + 2000).size(), heap->slice(t0, t0 + 2000).size());
  EXPECT_EQ(mapped->span()[4321], ev[4321]);
  EXPECT_THROW(mapped->reserve(10), CheckError);
}

TEST(EventBufferTest, MapRejectsSectionsPastTheEnd) {
  const std::string path = test::ScratchDir("") + "/short.bin";
  { std::ofstream(path, std::ios::binary) << std::string(64, '\0'); }
  auto file = MappedFile::Open(path);
  ASSERT_TRUE(file.ok());
  auto r = EventBuffer::Map(*file, 0, 5, 0, 1, 0);  // 5 events need 80 bytes
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kBadInput);
  EXPECT_NE(r.status().message().find("past the end"), std::string::npos);
}

TEST(EventBufferTest, MappedFileReportsMissingFiles) {
  auto r = MappedFile::Open("/nonexistent/dir/file.raw");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("/nonexistent/dir/file.raw"), std::string::npos);
}

}  // namespace
}  // namespace saccade

namespace saccade {
namespace {

TEST(EventBufferTest, RejectsTimestampsThatWouldExplodeTheIndex) {
  EventBuffer b;
  ASSERT_TRUE(b.append(Event(0, 0, 0, 0)).ok());
  const Status st = b.append(Event(1'000'000'000'000'000LL, 0, 0, 0));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("48 h"), std::string::npos) << st.message();
  EXPECT_EQ(b.size(), 1u);
  EXPECT_LT(b.storage_bytes(), 1u << 20);
  EXPECT_FALSE(EventBuffer::FromVector({Event(0, 0, 0, 0), Event(INT64_MAX / 2, 0, 0, 0)}).ok());
}

}  // namespace
}  // namespace saccade

namespace saccade {
namespace {

// The first event older than its predecessor, found wherever it falls: in a
// block of 64, at a block's edge, in the tail, or against the previous batch.
TEST(FirstOutOfOrderTest, FindsTheExactEventWhereverItFalls) {
  std::vector<Event> ev(300);
  for (size_t i = 0; i < ev.size(); ++i) ev[i].t_us = 1000 + static_cast<int64_t>(i / 3);  // ties are in order
  EXPECT_EQ(FirstOutOfOrder(ev.data(), ev.size(), INT64_MIN), ev.size());
  EXPECT_EQ(FirstOutOfOrder(ev.data(), ev.size(), 1000), ev.size());
  EXPECT_EQ(FirstOutOfOrder(ev.data(), ev.size(), 1001), 0u);  // older than the previous batch's last
  EXPECT_EQ(FirstOutOfOrder(ev.data(), 0, 5000), 0u);
  for (size_t at : {1u, 63u, 64u, 65u, 127u, 128u, 200u, 255u, 256u, 299u}) {
    std::vector<Event> bad = ev;
    bad[at].t_us -= 5;
    if (at + 1 < bad.size()) bad[at + 1].t_us -= 7;  // a second one after it does not hide the first
    EXPECT_EQ(FirstOutOfOrder(bad.data(), bad.size(), INT64_MIN), at) << at;
  }
}

}  // namespace
}  // namespace saccade
