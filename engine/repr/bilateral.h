// Bilateral filter of a float image, as cv::bilateralFilter computes it for CV_32FC1
// (a disc of taps of radius diameter / 2, Gaussian space and range weights, the
// centre's weight 1, borders reflected without repeating the edge pixel), with
// the range weight computed directly instead of from a table, by a polynomial exp
// four or eight pixels at a time, and each pair's weight once for both pixels. The time surfaces' smoothing spends most
// of its time here. Values agree with OpenCV's to float rounding (its table's
// interpolation error is of the same order).
#pragma once

#include <opencv2/core.hpp>

namespace saccade::repr {

// src: CV_32FC1 without NaNs. dst is (re)allocated; it must not share src's data.
void BilateralFilter(const cv::Mat& src, cv::Mat& dst, int diameter, double sigma_range, double sigma_space);

namespace detail {
// The same filter; with row_pairs_in_registers false, the pairs within a row take the
// general path (for tests: both give the same bits).
void BilateralFilter(const cv::Mat& src, cv::Mat& dst, int diameter, double sigma_range, double sigma_space,
                     bool row_pairs_in_registers);
}  // namespace detail

}  // namespace saccade::repr
