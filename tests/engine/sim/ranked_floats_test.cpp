// RankedFloats against std::nth_element and std::max_element of a copy, value for value,
// as a simulation's per-pixel rates change a few at a time.
#include "engine/sim/ranked_floats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace saccade::sim {
namespace {

// What the event simulator's clock computed from a copy of the rates.
RankedFloats::KthAndMax Reference(std::vector<float> v, size_t k) {
  const auto q = v.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(v.begin(), q, v.end());
  return {*q, *std::max_element(q, v.end())};
}

TEST(RankedFloats, StartsAtZero) {
  RankedFloats r(5);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[3], 0.0f);
  EXPECT_EQ(r.kth_and_max(0).kth, 0.0f);
  EXPECT_EQ(r.kth_and_max(4).max, 0.0f);
}

TEST(RankedFloats, EveryRankOfASmallSetWithTies) {
  RankedFloats r(7);
  const float v[7] = {3.0f, 0.5f, 3.0f, 0.0f, 1e-30f, 7.25f, 0.5f};
  for (size_t i = 0; i < 7; ++i) r.set(i, v[i]);
  std::vector<float> sorted(v, v + 7);
  std::sort(sorted.begin(), sorted.end());
  for (size_t k = 0; k < 7; ++k) {
    EXPECT_EQ(r.kth_and_max(k).kth, sorted[k]) << "rank " << k;
    EXPECT_EQ(r.kth_and_max(k).max, 7.25f);
  }
  EXPECT_EQ(r[5], 7.25f);
}

TEST(RankedFloats, NegativeZeroAndBelowCountAsZero) {
  RankedFloats r(3);
  r.set(0, 2.0f);
  r.set(1, -0.0f);
  r.set(2, -5.0f);
  EXPECT_EQ(r[1], 0.0f);
  EXPECT_FALSE(std::signbit(r[1]));
  EXPECT_FALSE(std::signbit(r[2]));
  EXPECT_EQ(r.kth_and_max(0).kth, 0.0f);
  EXPECT_EQ(r.kth_and_max(1).kth, 0.0f);
  EXPECT_EQ(r.kth_and_max(2).kth, 2.0f);
  EXPECT_EQ(r.kth_and_max(0).max, 2.0f);
}

TEST(RankedFloats, ValuesInOneBucketAndAnInfinity) {
  // Floats that share their top 16 bits, so the rank is settled inside one bucket.
  RankedFloats r(6);
  for (size_t i = 0; i < 5; ++i)
    r.set(i, std::nextafter(1.0f, 2.0f) + static_cast<float>(i) * 1e-6f);
  r.set(5, std::numeric_limits<float>::infinity());
  std::vector<float> v;
  for (size_t i = 0; i < 6; ++i) v.push_back(r[i]);
  for (size_t k = 0; k < 6; ++k) {
    const auto want = Reference(v, k);
    EXPECT_EQ(r.kth_and_max(k).kth, want.kth) << "rank " << k;
    EXPECT_EQ(r.kth_and_max(k).max, want.max);
  }
}

TEST(RankedFloats, MatchesACopysNthElementWhileAFewValuesChangeAtATime) {
  // 61,000 rates, as forward-collision's tile samples, most near zero with a long tail
  // (log-uniform over 12 decades) and repeats; 400 of them change before each query.
  const size_t n = 61000;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> decade(-9.0, 3.0);
  std::uniform_int_distribution<size_t> pick(0, n - 1);
  std::bernoulli_distribution zero(0.3), repeat(0.1);
  const auto draw = [&] {
    return zero(rng) ? 0.0f : static_cast<float>(std::pow(10.0, decade(rng)));
  };
  RankedFloats r(n);
  std::vector<float> copy(n, 0.0f);
  for (size_t i = 0; i < n; ++i) r.set(i, copy[i] = draw());
  for (int step = 0; step < 100; ++step) {
    for (int c = 0; c < 400; ++c) {
      const size_t i = pick(rng);
      const float v = repeat(rng) ? copy[pick(rng)] : draw();
      r.set(i, copy[i] = v);
    }
    for (const double share : {0.995, 0.5, 0.0, 1.0}) {
      const size_t k = static_cast<size_t>(share * static_cast<double>(n - 1));
      const auto got = r.kth_and_max(k), want = Reference(copy, k);
      ASSERT_EQ(got.kth, want.kth) << "step " << step << " share " << share;
      ASSERT_EQ(got.max, want.max) << "step " << step;
    }
  }
}

}  // namespace
}  // namespace saccade::sim
