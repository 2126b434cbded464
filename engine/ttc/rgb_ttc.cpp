#include "engine/ttc/rgb_ttc.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include "engine/io/frames.h"

namespace saccade::ttc {

namespace {

cv::Rect Clip(const Rect& r, double margin, const cv::Size& size) {
  const Rect g = r.shrunk(-margin);
  const int x0 = std::max(0, static_cast<int>(std::floor(g.x0))), y0 = std::max(0, static_cast<int>(std::floor(g.y0)));
  const int x1 = std::min(size.width, static_cast<int>(std::ceil(g.x1)));
  const int y1 = std::min(size.height, static_cast<int>(std::ceil(g.y1)));
  return cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
}

}  // namespace

RgbTtcResult EstimateRgbTtc(const cv::Mat& prev, const Rect& prev_box, const cv::Mat& cur, const Rect& cur_box,
                            double dt_s, const RgbTtcOptions& opt) {
  RgbTtcResult out;
  if (prev.empty() || cur.empty() || !(dt_s > 0)) return out;
  const cv::Mat g0 = io::Grey8(prev), g1 = io::Grey8(cur);
  const cv::Rect r0 = Clip(prev_box, opt.box_margin, g0.size()), r1 = Clip(cur_box, opt.box_margin, g1.size());
  if (r0.area() < 64 || r1.area() < 64) return out;
  // Features of the box crops only (ORB's pyramid over a whole 2-megapixel frame
  // costs ten times more); positions are brought back to frame pixels.
  const auto orb = cv::ORB::create(opt.features);
  std::vector<cv::KeyPoint> k0, k1;
  cv::Mat d0, d1;
  // The crops extend past the box by ORB's border (it finds nothing within
  // edgeThreshold pixels of an image edge); a mask keeps the features in the box.
  const auto features = [&](const cv::Mat& g, const cv::Rect& r, std::vector<cv::KeyPoint>* k, cv::Mat* d) {
    const int pad = orb->getEdgeThreshold() + 1;
    const cv::Rect crop = (r + cv::Size(2 * pad, 2 * pad) - cv::Point(pad, pad)) & cv::Rect(0, 0, g.cols, g.rows);
    cv::Mat mask = cv::Mat::zeros(crop.size(), CV_8U);
    mask(r - crop.tl()).setTo(255);
    orb->detectAndCompute(g(crop), mask, *k, *d);
    for (auto& kp : *k) kp.pt += cv::Point2f(static_cast<float>(crop.x), static_cast<float>(crop.y));
  };
  features(g0, r0, &k0, &d0);
  features(g1, r1, &k1, &d1);
  if (d0.empty() || d1.empty()) return out;
  cv::BFMatcher matcher(cv::NORM_HAMMING, true);
  std::vector<cv::DMatch> matches;
  matcher.match(d0, d1, matches);
  out.matches = static_cast<int>(matches.size());
  if (out.matches < opt.min_matches) return out;
  std::vector<cv::Point2f> p0, p1;
  for (const auto& m : matches) {
    p0.push_back(k0[static_cast<size_t>(m.queryIdx)].pt);
    p1.push_back(k1[static_cast<size_t>(m.trainIdx)].pt);
  }
  std::vector<uchar> inl;
  const cv::Mat A = cv::estimateAffinePartial2D(p0, p1, inl, cv::RANSAC, opt.ransac_px, 2000, 0.995, 20);
  if (A.empty()) return out;
  out.inliers = cv::countNonZero(inl);
  if (out.inliers < opt.min_matches) return out;
  out.scale = std::hypot(A.at<double>(0, 0), A.at<double>(1, 0));
  out.divergence = (out.scale - 1) / dt_s;
  out.ok = std::isfinite(out.divergence);
  return out;
}

}  // namespace saccade::ttc
