#include "engine/repr/linear_time_surface.h"

#include <algorithm>
#include <cmath>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "engine/repr/bilateral.h"

namespace saccade::repr {

namespace {

// The raw surface's images and where the gathering pass writes them.
motion::NearestTimes RawSurface(LinearTimeSurface* s, const motion::WindowEvents& ev, const motion::PixelRoi& roi,
                                const LtsOptions& opt) {
  s->roi = roi;
  const int w = std::max(1, roi.width()), h = std::max(1, roi.height());
  s->empty_value = 0.5 * ev.span_s;
  s->raw.create(h, w, CV_32F);
  s->count.create(h, w, CV_32S);
  if (roi.empty()) {  // a 1x1 surface without events
    s->raw.setTo(s->empty_value);
    s->count.setTo(0);
  }
  motion::NearestTimes nt;
  nt.polarity = opt.polarity == PolaritySelect::kOn ? 1 : opt.polarity == PolaritySelect::kOff ? -1 : 0;
  nt.empty = static_cast<float>(s->empty_value);
  nt.t = s->raw.ptr<float>();
  nt.count = s->count.ptr<int32_t>();
  return nt;
}

}  // namespace

void SmoothLinearTimeSurface(LinearTimeSurface* s, const LtsOptions& opt) {
  if (!opt.smooth) return;
  // The intermediates are kept per thread: fresh full-sensor images cost page faults.
  thread_local cv::Mat m, b;
  cv::medianBlur(s->raw, m, 3);
  if (opt.bilateral_diameter > 0)
    BilateralFilter(m, b, opt.bilateral_diameter, opt.bilateral_sigma_time_s, opt.bilateral_sigma_space_px);
  else
    b = m;
  if (opt.gaussian_sigma_px > 0) cv::GaussianBlur(b, s->smoothed, cv::Size(0, 0), opt.gaussian_sigma_px);
  else b.copyTo(s->smoothed);
}

LinearTimeSurface BuildLinearTimeSurface(const motion::WindowEvents& ev, const motion::PixelRoi& roi,
                                         const LtsOptions& opt) {
  LinearTimeSurface s;
  const motion::NearestTimes nt = RawSurface(&s, ev, roi, opt);
  if (!roi.empty()) motion::GatherNearestTimes(ev, roi, nt);
  SmoothLinearTimeSurface(&s, opt);
  return s;
}

LinearTimeSurface BuildLinearTimeSurface(const motion::WindowEvents& ev, const motion::PixelRoi& roi,
                                         const LtsOptions& opt, std::optional<motion::PixelEventIndex>* index) {
  LinearTimeSurface s;
  BuildLinearTimeSurfaceInto(ev, roi, opt, &s, index);
  return s;
}

void BuildLinearTimeSurfaceInto(const motion::WindowEvents& ev, const motion::PixelRoi& roi, const LtsOptions& opt,
                                LinearTimeSurface* s, std::optional<motion::PixelEventIndex>* index) {
  const motion::NearestTimes nt = RawSurface(s, ev, roi, opt);
  if (index->has_value()) (*index)->Rebuild(ev, roi, roi.empty() ? nullptr : &nt);
  else index->emplace(ev, roi, roi.empty() ? nullptr : &nt);
  if (opt.smooth) SmoothLinearTimeSurface(s, opt);
  else s->smoothed.release();
}

cv::Mat LinearTimeSurfaceImage(const EventSpan& window, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(38, 27, 22));  // the views' background (BGR)
  if (window.empty() || width <= 0 || height <= 0) return img;
  const motion::Undistorter ideal(width, height, motion::PixelFrame::ImageCentre(width, height));
  const motion::WindowEvents ev = motion::MakeWindow(window, ideal);
  const LinearTimeSurface lts = BuildLinearTimeSurface(ev, motion::PixelRoi{0, 0, width, height});
  const cv::Mat& S = lts.surface();
  const double half = lts.empty_value > 0 ? lts.empty_value : 1.0;  // T / 2
  for (int y = 0; y < height; ++y) {
    const float* s = S.ptr<float>(y);
    cv::Vec3b* o = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      // Where the smoothing left the empty value (+T/2), no event is near.
      if (std::fabs(s[x] - lts.empty_value) < 0.02 * half) continue;
      // t - t_ref in [-T/2, T/2]: blue (earlier) through white to red (later).
      const double f = std::clamp(s[x] / half, -1.0, 1.0);
      const double a = 1.0 - std::fabs(f);
      const auto c = [&](double full) { return cv::saturate_cast<uint8_t>(255.0 * a + full * (1.0 - a)); };
      o[x] = f < 0 ? cv::Vec3b(c(255), c(60), c(40)) : cv::Vec3b(c(40), c(60), c(255));
    }
  }
  return img;
}

}  // namespace saccade::repr
