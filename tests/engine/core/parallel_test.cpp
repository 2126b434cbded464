#include "engine/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <thread>
#include <vector>

namespace saccade {
namespace {

TEST(ParallelFor, OneContiguousBlockPerThreadCoveringTheRangeOnce) {
  std::vector<int> hits(1001, 0);
  std::atomic<size_t> calls{0};
  ParallelFor(hits.size(), [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) ++hits[i];
    ++calls;
  });
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_EQ(calls.load(), ParallelThreads());
}

TEST(ParallelForChunks, EveryItemOnceWithChunksOfTheGivenSize) {
  for (size_t chunk : {1u, 7u, 64u, 5000u}) {
    std::vector<int> hits(1003, 0);
    std::atomic<size_t> longest{0}, calls{0};
    ParallelForChunks(hits.size(), chunk, [&](size_t b, size_t e) {
      ASSERT_LT(b, e);
      ASSERT_LE(e, hits.size());
      for (size_t i = b; i < e; ++i) ++hits[i];
      size_t len = e - b, cur = longest.load();
      while (len > cur && !longest.compare_exchange_weak(cur, len)) {}
      ++calls;
    });
    for (int h : hits) EXPECT_EQ(h, 1) << "chunk " << chunk;
    EXPECT_EQ(longest.load(), std::min(chunk, hits.size()));
    EXPECT_EQ(calls.load(), (hits.size() + chunk - 1) / chunk);
  }
}

TEST(ParallelForChunks, ZeroChunkIsOneItemAtATimeAndEmptyRangeCallsNothing) {
  std::atomic<size_t> calls{0};
  ParallelForChunks(0, 4, [&](size_t, size_t) { ++calls; });
  EXPECT_EQ(calls.load(), 0u);
  ParallelForChunks(5, 0, [&](size_t b, size_t e) {
    EXPECT_EQ(e, b + 1);
    ++calls;
  });
  EXPECT_EQ(calls.load(), ParallelThreads() == 1 ? 1u : 5u);
}

TEST(ParallelFor, CallsFromTwoThreadsAtOnceBothComplete) {
  // Simulation renders events and RGB frames on two threads that share the pool.
  std::vector<long> a(20000), b(20000);
  std::thread other([&] {
    for (int rep = 0; rep < 50; ++rep)
      ParallelForChunks(b.size(), 64, [&](size_t s, size_t e) {
        for (size_t i = s; i < e; ++i) b[i] += 1;
      });
  });
  for (int rep = 0; rep < 50; ++rep)
    ParallelFor(a.size(), [&](size_t s, size_t e) {
      for (size_t i = s; i < e; ++i) a[i] += 2;
    });
  other.join();
  EXPECT_EQ(std::accumulate(a.begin(), a.end(), 0L), 2L * 50 * 20000);
  EXPECT_EQ(std::accumulate(b.begin(), b.end(), 0L), 1L * 50 * 20000);
}

}  // namespace
}  // namespace saccade
