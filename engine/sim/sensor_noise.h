// The RGB camera's sensor noise and 8-bit encoding, fast and to the bit what the
// standard library's generators give.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include <opencv2/core.hpp>

namespace saccade::sim {

// std::mt19937 (MT19937, Matsumoto and Nishimura 1998, as the C++ standard defines
// it), producing a whole round of 624 outputs at a time in loops the compiler
// vectorises. It returns what std::mt19937(std::seed_seq(seed)) returns.
class Mt19937Rounds {
 public:
  static constexpr size_t kRound = 624;
  explicit Mt19937Rounds(std::initializer_list<uint32_t> seed);
  // The next kRound outputs, in the order std::mt19937 returns them.
  void next(uint32_t* out);

 private:
  uint32_t x_[kRound];
};

// The first n values of a fresh std::normal_distribution<float>(0, sigma) drawn from
// rng, as libstdc++ computes them: Marsaglia's polar method on uniforms of
// std::generate_canonical<float>, each accepted pair giving two values, y first.
// Whole rounds of rng are consumed; the rest of the last one is dropped.
void DrawNormal(Mt19937Rounds* rng, float sigma, float* out, size_t n);

// The RGB camera's 8-bit BGR frame from its linear RGB image (CV_32FC3, RGB order):
// display gamma 1/2.2 and Gaussian noise of sigma 8-bit levels, then rounded and
// saturated. Row y draws its noise from std::mt19937 seeded with
// std::seed_seq{seed ^ 0x9e3779b9, frame, y}, so the frame does not depend on threads.
// Each value is 255 * std::pow(clamp(v, 0, 1), 1 / 2.2f) + noise, rounded like
// cv::saturate_cast<uint8_t>, to the bit: where a faster power is used, a value close
// enough to a rounding boundary for its error to matter is computed again exactly.
cv::Mat EncodeRgbFrame(const cv::Mat& linear_rgb, float sigma, unsigned seed, unsigned frame);

namespace detail {
// The fast power of EncodeRgbFrame, a^(1/2.2f) for a in [2^-40, 1], for n values (for
// its test; false, and nothing written, where the CPU has no AVX2 and FMA).
bool GammaPowerFast(const float* a, float* p, size_t n);

// EncodeRgbFrame as first defined, one std::normal_distribution<float> per row and
// std::pow per value; its results are EncodeRgbFrame's where the library is libstdc++.
cv::Mat EncodeRgbFrameWithStd(const cv::Mat& linear_rgb, float sigma, unsigned seed, unsigned frame);
}  // namespace detail

}  // namespace saccade::sim
