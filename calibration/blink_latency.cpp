#include "calibration/blink_latency.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace saccade::calib {

namespace {

constexpr double kSmoothSigmaPx = 0.8;
constexpr int64_t kNone = std::numeric_limits<int64_t>::max();

}  // namespace

BlinkDelays MeasureBlinkDelays(const EventSpan& events, int width, int height, const std::vector<BlinkFrame>& frames,
                               const StillInterval& still) {
  BlinkDelays out;
  if (width <= 0 || height <= 0) return out;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  std::vector<double> delay_sum(n, 0.0);
  std::vector<int> delays(n, 0);
  std::vector<int64_t> first(n);
  std::vector<int64_t> times;
  for (size_t k : still.frames) {
    if (k >= frames.size()) continue;
    const EventSpan period = events.slice(frames[k].t0_us, frames[k].t1_us);
    for (const bool on : {false, true}) {
      times.clear();
      for (const Event& e : period)
        if (static_cast<bool>(e.polarity) == on) times.push_back(e.t_us);
      if (times.size() < 100) continue;  // no switch of this polarity in the period
      const auto q = times.begin() + static_cast<std::ptrdiff_t>(times.size() / 100);
      std::nth_element(times.begin(), q, times.end());
      const int64_t onset = *q;
      std::fill(first.begin(), first.end(), kNone);
      for (const Event& e : period) {
        if (static_cast<bool>(e.polarity) != on || e.t_us < onset || e.x >= width || e.y >= height) continue;
        int64_t& f = first[static_cast<size_t>(e.y) * static_cast<size_t>(width) + e.x];
        f = std::min(f, e.t_us - onset);
      }
      for (size_t i = 0; i < n; ++i)
        if (first[i] != kNone) delay_sum[i] += static_cast<double>(first[i]), ++delays[i];
    }
  }
  // Both polarities in at least half the periods: as many delays as periods.
  const int need = std::max<int>(1, static_cast<int>(still.frames.size()));
  cv::Mat d(height, width, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  std::vector<float> firing;
  for (size_t i = 0; i < n; ++i)
    if (delays[i] >= need) {
      const float v = static_cast<float>(delay_sum[i] / delays[i]);
      d.at<float>(static_cast<int>(i / static_cast<size_t>(width)), static_cast<int>(i % static_cast<size_t>(width))) = v;
      firing.push_back(v);
    }
  if (firing.empty()) return out;
  const auto mid = firing.begin() + static_cast<std::ptrdiff_t>(firing.size() / 2);
  std::nth_element(firing.begin(), mid, firing.end());
  out.median_us = *mid;
  const auto late = firing.begin() + static_cast<std::ptrdiff_t>(firing.size() * 99 / 100);
  std::nth_element(firing.begin(), late, firing.end());
  out.late_us = std::max<double>(*late, out.median_us + 1.0);
  out.delay_us = d;
  return out;
}

const std::vector<double>& LatencyLeads() {
  static const std::vector<double> leads = {0.03, 0.1, 0.3, 1.0};
  return leads;
}

cv::Mat LatencyImage(const BlinkDelays& delays, double lead) {
  if (delays.empty()) return {};
  const double d0 = delays.median_us, s = std::max(1e-3, lead * (delays.late_us - d0));
  cv::Mat img(delays.delay_us.size(), CV_8U, cv::Scalar(255));
  for (int y = 0; y < img.rows; ++y) {
    const float* d = delays.delay_us.ptr<float>(y);
    uchar* row = img.ptr<uchar>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (!std::isfinite(d[x])) continue;
      const double c = (d0 + s) / (std::max<double>(d[x], d0) + s);
      row[x] = cv::saturate_cast<uchar>(255.0 * (1.0 - c));
    }
  }
  return img;
}

bool RefineCornersByLatency(const cv::Mat& latency_image, const cv::Size& pattern, std::vector<cv::Point2f>* corners) {
  if (latency_image.empty() || corners->size() != static_cast<size_t>(pattern.area())) return false;
  const double spacing = SmallestCornerSpacing(*corners, pattern);
  const int half = std::clamp(static_cast<int>(spacing / 3), 2, 7);
  cv::Mat smooth;
  cv::GaussianBlur(latency_image, smooth, cv::Size(), kSmoothSigmaPx);
  std::vector<cv::Point2f> refined = *corners;
  cv::cornerSubPix(smooth, refined, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 0.001));
  for (size_t i = 0; i < refined.size(); ++i)
    if (!std::isfinite(refined[i].x) || !std::isfinite(refined[i].y) ||
        cv::norm(refined[i] - (*corners)[i]) > 0.25 * spacing)
      return false;
  *corners = std::move(refined);
  return true;
}

}  // namespace saccade::calib
