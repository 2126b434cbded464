#include "engine/core/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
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

TEST(ParallelFor, BlocksAreTheThreadsSharesWhoeverRunsThem) {
  // Any thread may take any block, but the blocks begin and end where the shares do.
  for (size_t n : {2u, 3u, 1000u, 1001u}) {
    std::mutex m;
    std::vector<std::pair<size_t, size_t>> blocks;
    ParallelFor(n, [&](size_t b, size_t e) {
      std::lock_guard<std::mutex> lock(m);
      blocks.emplace_back(b, e);
    });
    std::sort(blocks.begin(), blocks.end());
    const size_t T = ParallelThreads();
    std::vector<std::pair<size_t, size_t>> expected;
    for (size_t k = 0; k < T; ++k)
      if (n * k / T < n * (k + 1) / T) expected.emplace_back(n * k / T, n * (k + 1) / T);
    EXPECT_EQ(blocks, expected) << "n " << n;
  }
}

TEST(ParallelForChunks, ManySmallCallsInARowEachFinishedWhenItReturns) {
  // Calls come faster than a sleeping worker wakes: each returns only when no
  // thread is still inside it, and a worker that wakes late touches no call that
  // has returned (its function and data are gone; ASan and TSan watch this).
  std::atomic<int> inside{0};
  for (int rep = 0; rep < 20000; ++rep) {
    std::vector<int> hits(3 + rep % 5, 0);
    ParallelForChunks(hits.size(), 1, [&](size_t b, size_t e) {
      ++inside;
      for (size_t i = b; i < e; ++i) ++hits[i];
      --inside;
    });
    ASSERT_EQ(inside.load(), 0) << "call " << rep;
    ASSERT_EQ(std::count(hits.begin(), hits.end(), 1), static_cast<long>(hits.size()))
        << "call " << rep;
    std::vector<int> shares(4 + rep % 3, 0);
    ParallelFor(shares.size(), [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) ++shares[i];
    });
    ASSERT_EQ(std::count(shares.begin(), shares.end(), 1), static_cast<long>(shares.size()))
        << "call " << rep;
  }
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
