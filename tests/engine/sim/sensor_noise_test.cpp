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

TEST(SensorNoise, TheVectorDrawsAreTheScalarOnesToTheBit) {
  for (unsigned row : {0u, 1u, 599u}) {
    const NoiseKey key = RowNoiseKey(7u, 3u, row);
    for (size_t n : {size_t{1}, size_t{2}, size_t{15}, size_t{16}, size_t{17}, size_t{31},
                     size_t{33}, size_t{5760}}) {
      for (float sigma : {2.0f, 0.37f, 0.0f}) {
        std::vector<float> fast(n + 1, 99.0f), ref(n + 1, 99.0f);
        DrawNormal(key, sigma, fast.data(), n);
        detail::DrawNormalScalar(key, sigma, ref.data(), n);
        for (size_t i = 0; i < n; ++i)
          ASSERT_EQ(std::memcmp(&fast[i], &ref[i], sizeof(float)), 0)
              << "row " << row << " n " << n << " value " << i << ": " << fast[i] << " vs "
              << ref[i];
        EXPECT_EQ(fast[n], 99.0f) << "wrote past n = " << n;
      }
    }
  }
  // A shorter draw is the start of a longer one.
  std::vector<float> a(100), b(37);
  DrawNormal(RowNoiseKey(1u, 2u, 3u), 1.0f, a.data(), a.size());
  DrawNormal(RowNoiseKey(1u, 2u, 3u), 1.0f, b.data(), b.size());
  EXPECT_TRUE(std::equal(b.begin(), b.end(), a.begin()));
}

// The normal distribution's CDF.
double Phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

TEST(SensorNoise, DrawsAreStandardNormal) {
  // 200 rows of 5760 values (a 1920-pixel RGB row): 1.15 M draws.
  std::vector<double> z;
  std::vector<float> row(5760);
  for (unsigned y = 0; y < 200; ++y) {
    DrawNormal(RowNoiseKey(1u, 0u, y), 1.0f, row.data(), row.size());
    z.insert(z.end(), row.begin(), row.end());
  }
  const double n = static_cast<double>(z.size());
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0, beyond1 = 0, beyond2 = 0, beyond3 = 0, worst = 0;
  for (double v : z) {
    ASSERT_TRUE(std::isfinite(v));
    worst = std::max(worst, std::abs(v));
    m1 += v, m2 += v * v, m3 += v * v * v, m4 += v * v * v * v;
    beyond1 += std::abs(v) > 1, beyond2 += std::abs(v) > 2, beyond3 += std::abs(v) > 3;
  }
  m1 /= n, m2 /= n, m3 /= n, m4 /= n;
  // Standard errors at this n: mean 0.0009, second moment 0.0013, third 0.0023, fourth 0.009.
  EXPECT_NEAR(m1, 0.0, 0.004);
  EXPECT_NEAR(m2, 1.0, 0.006);
  EXPECT_NEAR(m3, 0.0, 0.01);
  EXPECT_NEAR(m4, 3.0, 0.03);
  EXPECT_NEAR(beyond1 / n, 2 * (1 - Phi(1)), 0.002);   // 0.3173
  EXPECT_NEAR(beyond2 / n, 2 * (1 - Phi(2)), 0.0008);  // 0.0455
  EXPECT_NEAR(beyond3 / n, 2 * (1 - Phi(3)), 0.0002);  // 0.0027
  EXPECT_LT(worst, 5.8);                               // u >= 2^-24: r <= sqrt(48 ln 2) = 5.77
  EXPECT_GT(worst, 4.5);
  // Kolmogorov-Smirnov distance to the normal CDF: 1.36 / sqrt(n) = 0.0013 at 5 %.
  std::sort(z.begin(), z.end());
  double d = 0;
  for (size_t i = 0; i < z.size(); ++i) {
    const double f = Phi(z[i]);
    d = std::max({d, std::abs(f - static_cast<double>(i) / n),
                  std::abs(f - static_cast<double>(i + 1) / n)});
  }
  EXPECT_LT(d, 0.0016);
}

// Pearson correlation of a[i] and b[i].
double Correlation(const std::vector<float>& a, const std::vector<float>& b) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  const double n = static_cast<double>(a.size());
  for (size_t i = 0; i < a.size(); ++i)
    sa += a[i], sb += b[i], saa += a[i] * a[i], sbb += b[i] * b[i], sab += a[i] * b[i];
  return (sab / n - sa / n * sb / n) /
         std::sqrt((saa / n - sa / n * sa / n) * (sbb / n - sb / n * sb / n));
}

TEST(SensorNoise, DrawsAreUncorrelatedAcrossValuesRowsAndFrames) {
  const size_t w = 5760;
  std::vector<float> a, next_value, next_row, next_frame, other_seed, square_a, square_pair;
  std::vector<float> r0(w + 1), r1(w), f1(w), s1(w);
  for (unsigned y = 0; y < 100; ++y) {
    DrawNormal(RowNoiseKey(1u, 4u, y), 1.0f, r0.data(), w + 1);
    DrawNormal(RowNoiseKey(1u, 4u, y + 1), 1.0f, r1.data(), w);
    DrawNormal(RowNoiseKey(1u, 5u, y), 1.0f, f1.data(), w);
    DrawNormal(RowNoiseKey(2u, 4u, y), 1.0f, s1.data(), w);
    for (size_t i = 0; i < w; ++i) {
      a.push_back(r0[i]), next_value.push_back(r0[i + 1]);
      next_row.push_back(r1[i]), next_frame.push_back(f1[i]), other_seed.push_back(s1[i]);
    }
    // The two values of a pair share r: their squares must still be independent.
    for (size_t i = 0; i + 1 < w; i += 2)
      square_a.push_back(r0[i] * r0[i]), square_pair.push_back(r0[i + 1] * r0[i + 1]);
  }
  // 576,000 values: the standard error of a correlation is 0.0013.
  EXPECT_LT(std::abs(Correlation(a, next_value)), 0.006);
  EXPECT_LT(std::abs(Correlation(a, next_row)), 0.006);
  EXPECT_LT(std::abs(Correlation(a, next_frame)), 0.006);
  EXPECT_LT(std::abs(Correlation(a, other_seed)), 0.006);
  EXPECT_LT(std::abs(Correlation(square_a, square_pair)), 0.008);
}

TEST(SensorNoise, FramesAreTheDefinitionToTheBit) {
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
      const cv::Mat ref = detail::EncodeRgbFrameExact(linear, sigma, 11u, 3u);
      ASSERT_EQ(fast.type(), CV_8UC3);
      EXPECT_EQ(cv::norm(fast, ref, cv::NORM_INF), 0.0) << "width " << width << " sigma " << sigma;
    }
  }
  // A grey frame's noise has the deviation asked (levels), and another frame differs.
  const cv::Mat grey(120, 160, CV_32FC3, cv::Scalar::all(0.2));
  const cv::Mat f3 = EncodeRgbFrame(grey, 2.0f, 11u, 3u), f4 = EncodeRgbFrame(grey, 2.0f, 11u, 4u);
  cv::Scalar mean, dev;
  cv::meanStdDev(f3.reshape(1), mean, dev);
  EXPECT_NEAR(mean[0], 255.0 * std::pow(0.2, 1 / 2.2), 0.05);
  EXPECT_NEAR(dev[0], std::sqrt(4.0 + 1.0 / 12), 0.05);  // sigma 2 and the rounding's 1/12
  EXPECT_GT(cv::norm(f3, f4, cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(f3, EncodeRgbFrame(grey, 2.0f, 11u, 3u), cv::NORM_INF), 0.0);
}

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

TEST(SensorNoise, MeanOfSubframesIsOpenCvsSumAndDivisionToTheBit) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> unit(0.0f, 1.2f);
  // Every count above one that calibration-rig's rgb_subframes allows.
  for (int n = 2; n <= 64; ++n) {
    cv::Mat sum(37, 53, CV_32FC3), last(37, 53, CV_32FC3);
    for (int y = 0; y < sum.rows; ++y)
      for (int x = 0; x < sum.cols * 3; ++x) {
        sum.ptr<float>(y)[x] = unit(rng) * static_cast<float>(n - 1);
        last.ptr<float>(y)[x] = unit(rng);
      }
    // Zeros of both signs, the smallest normal and subnormal values, a power of two.
    const float special[] = {0.0f,
                             -0.0f,
                             std::numeric_limits<float>::min(),
                             std::numeric_limits<float>::denorm_min(),
                             3 * std::numeric_limits<float>::denorm_min(),
                             0.5f};
    for (int k = 0; k < 6; ++k)
      for (int j = 0; j < 6; ++j)
        sum.ptr<float>(k)[j] = special[k], last.ptr<float>(k)[j] = special[j];
    cv::Mat expected = sum.clone();
    expected += last;
    expected /= static_cast<double>(n);
    MeanOfSubframes(&sum, last, n);
    EXPECT_EQ(std::memcmp(sum.data, expected.data, sum.total() * sum.elemSize()), 0) << "n " << n;
  }
}

}  // namespace
}  // namespace saccade::sim
