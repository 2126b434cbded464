// The RGB camera's sensor noise and 8-bit encoding, fast and to the bit what the
// definitions (one value at a time, std::pow for the gamma) give.
#pragma once

#include <cstddef>
#include <cstdint>

#include <opencv2/core.hpp>

namespace saccade::sim {

// The two 32-bit keys of one row's noise.
struct NoiseKey {
  uint32_t a, b;
};

// The key of row `row` of frame `frame` of a sequence made with `seed`.
NoiseKey RowNoiseKey(unsigned seed, unsigned frame, unsigned row);

// The first n values of a row's Gaussian noise, mean 0 and deviation sigma: value i
// depends on the key and i alone (a counter-based generator: a hash of i, pairs of
// values by the Box-Muller transform; sensor_noise.cpp has the definition). Eight
// pairs at a time where the CPU has AVX2, to the bit what detail::DrawNormalScalar gives.
void DrawNormal(NoiseKey key, float sigma, float* out, size_t n);

// The RGB camera's 8-bit BGR frame from its linear RGB image (CV_32FC3, RGB order):
// display gamma 1/2.2 and Gaussian noise of sigma 8-bit levels, then rounded and
// saturated. Row y's noise is DrawNormal(RowNoiseKey(seed, frame, y)), value 3x + c
// for channel c of pixel x, so the frame does not depend on threads.
// Each value is 255 * std::pow(clamp(v, 0, 1), 1 / 2.2f) + noise, rounded like
// cv::saturate_cast<uint8_t>, to the bit: where a faster power is used, a value close
// enough to a rounding boundary for its error to matter is computed again exactly.
cv::Mat EncodeRgbFrame(const cv::Mat& linear_rgb, float sigma, unsigned seed, unsigned frame);

// An exposure's mean from the sum of its first n - 1 subframes (CV_32FC3, n >= 2)
// and its last: sum = (sum + last) / n in one pass, to the bit what OpenCV's
// `sum += last; sum /= n` gives (which scales a float image by float(1 / n)).
void MeanOfSubframes(cv::Mat* sum, const cv::Mat& last, int n);

namespace detail {
// The fast power of EncodeRgbFrame, a^(1/2.2f) for a in [2^-40, 1], for n values (for
// its test; false, and nothing written, where the CPU has no AVX2 and FMA).
bool GammaPowerFast(const float* a, float* p, size_t n);

// DrawNormal one pair at a time, without vectors: the definition.
void DrawNormalScalar(NoiseKey key, float sigma, float* out, size_t n);

// EncodeRgbFrame as defined: DrawNormalScalar per row and std::pow per value.
cv::Mat EncodeRgbFrameExact(const cv::Mat& linear_rgb, float sigma, unsigned seed, unsigned frame);
}  // namespace detail

}  // namespace saccade::sim
