#include "engine/sim/sensor_noise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace saccade::sim {
namespace {

void ExpectStandardRounds(std::initializer_list<uint32_t> seed) {
  std::seed_seq seq(seed);
  std::mt19937 reference(seq);
  Mt19937Rounds rounds(seed);
  uint32_t out[Mt19937Rounds::kRound];
  for (int round = 0; round < 20; ++round) {
    rounds.next(out);
    for (size_t i = 0; i < Mt19937Rounds::kRound; ++i)
      ASSERT_EQ(out[i], reference()) << "seed of " << seed.size() << " words, round " << round << " output " << i;
  }
}

TEST(SensorNoise, RoundsAreTheStandardMersenneTwister) {
  ExpectStandardRounds({});
  ExpectStandardRounds({0u});
  ExpectStandardRounds({0u, 7u, 99u});
  ExpectStandardRounds({12345u, 0x9e3779b9u, 4000000000u});
  ExpectStandardRounds({1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u, 9u});
}

#if defined(__GLIBCXX__)
// libstdc++'s normal_distribution is the definition the frames were made with.
TEST(SensorNoise, NormalDrawsAreLibstdcxxsToTheBit) {
  for (unsigned s : {3u, 4u, 77u}) {
    for (size_t n : {size_t{1}, size_t{2}, size_t{5}, size_t{489}, size_t{490}, size_t{491}, size_t{5760}}) {
      for (float sigma : {2.0f, 0.37f}) {
        std::seed_seq a{s, 1u, 2u};
        std::mt19937 rng(a);
        std::normal_distribution<float> reference(0.0f, sigma);
        Mt19937Rounds rounds({s, 1u, 2u});
        std::vector<float> out(n);
        DrawNormal(&rounds, sigma, out.data(), n);
        for (size_t i = 0; i < n; ++i) {
          const float want = reference(rng);
          ASSERT_EQ(std::memcmp(&out[i], &want, sizeof(float)), 0)
              << "seed " << s << " n " << n << " draw " << i << ": " << out[i] << " vs " << want;
        }
      }
    }
  }
}

TEST(SensorNoise, FramesAreTheReferenceToTheBit) {
  // Values of every kind: random, each 8-bit level's rounding boundary and the floats
  // next to it (with no noise these are the hardest cases), 0, 1, out of range,
  // subnormal, tiny and NaN; odd widths leave a partial vector at each row's end.
  std::vector<float> values;
  std::mt19937 pick(5);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int i = 0; i < 20000; ++i) values.push_back(unit(pick));
  for (int k = 0; k < 256; ++k) {
    float b = std::pow((k + 0.5f) / 255.0f, 2.2f);
    for (int step = 0; step < 4; ++step) b = std::nextafter(b, 0.0f);
    for (int step = 0; step < 9; ++step, b = std::nextafter(b, 2.0f)) values.push_back(b);
  }
  for (float v : {0.0f, -0.0f, 1.0f, 1.5f, -0.25f, 1e-30f, 1e-41f, 0x1p-40f, 0x1p-41f, 1e-12f, 0.999999f,
                  std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()})
    for (int r = 0; r < 9; ++r) values.push_back(v);
  for (int width : {37, 64}) {
    const int rows = static_cast<int>((values.size() + 3 * width - 1) / (3 * width));
    cv::Mat linear(rows, width, CV_32FC3, cv::Scalar::all(0.5));
    std::copy(values.begin(), values.end(), linear.ptr<float>(0));
    for (float sigma : {0.0f, 2.0f}) {
      const cv::Mat fast = EncodeRgbFrame(linear, sigma, 11u, 3u);
      const cv::Mat ref = detail::EncodeRgbFrameWithStd(linear, sigma, 11u, 3u);
      ASSERT_EQ(fast.type(), CV_8UC3);
      EXPECT_EQ(cv::norm(fast, ref, cv::NORM_INF), 0.0) << "width " << width << " sigma " << sigma;
    }
  }
}
#endif

TEST(SensorNoise, FastPowerIsWellInsideItsRoundingMargin) {
  // Every 61st float from 2^-40 to 1 and the last thousand below 1: 255 a^(1/2.2) is
  // off by less than 5e-5 (1.5e-5 measured), a fortieth of the margin at which a value
  // is computed again.
  std::vector<float> a;
  for (uint32_t bits = 0x2b800000u; bits <= 0x3f800000u; bits += 61) {
    float v;
    std::memcpy(&v, &bits, sizeof v);
    a.push_back(v);
  }
  for (float v = 1.0f, k = 0; k < 1000; ++k) a.push_back(v = std::nextafter(v, 0.0f));
  std::vector<float> p(a.size());
  if (!detail::GammaPowerFast(a.data(), p.data(), a.size())) GTEST_SKIP() << "no AVX2 and FMA here";
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, 255.0 * std::abs(static_cast<double>(p[i]) - std::pow(static_cast<double>(a[i]), static_cast<double>(1.0f / 2.2f))));
  EXPECT_LT(worst, 5e-5);
  float one = 1.0f, p_one = 0.0f;
  ASSERT_TRUE(detail::GammaPowerFast(&one, &p_one, 1));
  EXPECT_EQ(p_one, 1.0f);
}

}  // namespace
}  // namespace saccade::sim
