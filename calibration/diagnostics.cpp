#include "calibration/diagnostics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace saccade::calib {

namespace {

std::vector<cv::Point3f> BoardPoints(const CheckerboardOptions& board) {
  std::vector<cv::Point3f> obj;
  for (const auto& c : board.corner_positions())
    obj.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), 0.f);
  return obj;
}

}  // namespace

std::vector<ViewResiduals> Residuals(const MonoResult& mono, const std::vector<CornerView>& views,
                                     const CheckerboardOptions& board) {
  std::map<std::string, const CornerView*> by_name;
  for (const auto& v : views)
    if (v.found) by_name.emplace(v.name, &v);
  const std::vector<cv::Point3f> obj = BoardPoints(board);
  const cv::Mat K = mono.camera.cv_K(), D = mono.camera.cv_dist();
  std::vector<ViewResiduals> out;
  for (size_t i = 0; i < mono.views.size() && i < mono.rvecs.size(); ++i) {
    const auto it = by_name.find(mono.views[i]);
    if (it == by_name.end() || it->second->corners.size() != obj.size()) continue;
    ViewResiduals r;
    r.name = mono.views[i];
    r.detected = it->second->corners;
    if (mono.camera.distortion_model() == DistortionModel::kEquidistant) {
      std::vector<cv::Point3d> od(obj.begin(), obj.end());
      std::vector<cv::Point2d> pd;
      cv::fisheye::projectPoints(od, pd, mono.rvecs[i], mono.tvecs[i], K, D);
      for (const auto& p : pd)
        r.reprojected.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    } else {
      cv::projectPoints(obj, mono.rvecs[i], mono.tvecs[i], K, D, r.reprojected);
    }
    double sum = 0;
    for (size_t k = 0; k < obj.size(); ++k) {
      const cv::Point2f e = r.reprojected[k] - r.detected[k];
      sum += e.dot(e);
    }
    r.rms_px = std::sqrt(sum / static_cast<double>(obj.size()));
    out.push_back(std::move(r));
  }
  return out;
}

cv::Mat CoverageMap(const std::vector<CornerView>& views, cv::Size image, int cells_x,
                    int cells_y) {
  cv::Mat map = cv::Mat::zeros(std::max(1, cells_y), std::max(1, cells_x), CV_32S);
  if (image.area() <= 0) return map;
  for (const auto& v : views) {
    if (!v.found) continue;
    for (const auto& p : v.corners) {
      const int cx = static_cast<int>(std::floor(p.x * map.cols / image.width));
      const int cy = static_cast<int>(std::floor(p.y * map.rows / image.height));
      if (cx >= 0 && cy >= 0 && cx < map.cols && cy < map.rows) ++map.at<int>(cy, cx);
    }
  }
  return map;
}

double CoverageFraction(const cv::Mat& coverage) {
  if (coverage.empty()) return 0;
  return static_cast<double>(cv::countNonZero(coverage)) / static_cast<double>(coverage.total());
}

namespace {

struct Rectification {
  cv::Mat R1, R2, P1, P2;
};

// Both cameras rectified into the first camera's size (their rows must agree).
Rectification Rectify(const StereoResult& s) {
  const CameraModel& c1 = s.first_camera;
  const CameraModel& c2 = s.second_camera;
  cv::Mat R(3, 3, CV_64F), T(3, 1, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = s.second_from_first.rotation(r, c);
    T.at<double>(r) = s.second_from_first.translation[r];
  }
  Rectification out;
  cv::Mat Q;
  cv::stereoRectify(c1.cv_K(), c1.cv_dist(), c2.cv_K(), c2.cv_dist(), cv::Size(c1.width(), c1.height()), R, T, out.R1,
                    out.R2, out.P1, out.P2, Q, 0, -1);
  return out;
}

cv::Mat Remapped(const cv::Mat& image, const CameraModel& cam, const cv::Mat& Rr, const cv::Mat& P, cv::Size size) {
  cv::Mat K = cam.cv_K().clone();
  const double scale = cam.width() > 0 ? static_cast<double>(image.cols) / cam.width() : 1.0;
  K.row(0) *= scale;
  K.row(1) *= scale;
  cv::Mat mx, my, out;
  cv::initUndistortRectifyMap(K, cam.cv_dist(), Rr, P, size, CV_32FC1, mx, my);
  cv::remap(image, out, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(40));
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  return out;
}

}  // namespace

cv::Mat RectifiedPair(const StereoResult& s, const cv::Mat& first, const cv::Mat& second) {
  if (first.empty() || second.empty() || s.first_camera.distortion_model() == DistortionModel::kEquidistant) return {};
  const Rectification r = Rectify(s);
  const cv::Size size(s.first_camera.width(), s.first_camera.height());
  const cv::Mat a = Remapped(first, s.first_camera, r.R1, r.P1, size);
  const cv::Mat b = Remapped(second, s.second_camera, r.R2, r.P2, size);
  cv::Mat out;
  cv::hconcat(a, b, out);
  for (int y = 12; y < out.rows; y += 24) cv::line(out, cv::Point(0, y), cv::Point(out.cols - 1, y), cv::Scalar(0, 200, 0), 1);
  return out;
}

double RectifiedRowErrorPx(const StereoResult& s, const std::vector<CornerView>& first,
                           const std::vector<CornerView>& second) {
  const CameraModel& c1 = s.first_camera;
  const CameraModel& c2 = s.second_camera;
  if (c1.distortion_model() == DistortionModel::kEquidistant) return std::nan("");
  const Rectification rect = Rectify(s);
  const cv::Mat &R1 = rect.R1, &R2 = rect.R2, &P1 = rect.P1, &P2 = rect.P2;
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < first.size() && i < second.size(); ++i) {
    if (!first[i].found || !second[i].found || first[i].corners.size() != second[i].corners.size())
      continue;
    std::vector<cv::Point2f> a = first[i].corners, b = second[i].corners;
    const cv::Point2f d1 = a.back() - a.front(), d2 = b.back() - b.front();
    if (d1.dot(d2) < 0) std::reverse(b.begin(), b.end());  // as CalibrateStereo pairs them
    std::vector<cv::Point2f> ra, rb;
    cv::undistortPoints(a, ra, c1.cv_K(), c1.cv_dist(), R1, P1);
    cv::undistortPoints(b, rb, c2.cv_K(), c2.cv_dist(), R2, P2);
    for (size_t k = 0; k < ra.size(); ++k) sum += std::fabs(ra[k].y - rb[k].y), ++n;
  }
  return n ? sum / static_cast<double>(n) : std::nan("");
}

cv::Mat TransferMap(const Rig& rig, const detect::BoxTransfer& plane) {
  const CameraModel& ev = rig.event_camera;
  cv::Mat map(ev.height(), ev.width(), CV_32FC2);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < map.rows; ++y) {
    auto* row = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < map.cols; ++x) {
      const auto p = detect::TransferPoint(Eigen::Vector2d(x, y), rig, plane);
      row[x] = p ? cv::Vec2f(static_cast<float>(p->x()), static_cast<float>(p->y()))
                 : cv::Vec2f(nan, nan);
    }
  }
  return map;
}

double ParallaxPx(const Rig& rig, const detect::BoxTransfer& plane, double point_depth_m) {
  constexpr int kGrid = 9;
  detect::BoxTransfer truth;
  truth.depth_m = point_depth_m;
  double worst = 0;
  for (int j = 0; j < kGrid; ++j)
    for (int i = 0; i < kGrid; ++i) {
      const Eigen::Vector2d px((i + 0.5) * rig.event_camera.width() / kGrid,
                               (j + 0.5) * rig.event_camera.height() / kGrid);
      const auto a = detect::TransferPoint(px, rig, plane),
                 b = detect::TransferPoint(px, rig, truth);
      if (a && b) worst = std::max(worst, (*a - *b).norm());
    }
  return worst;
}

}  // namespace saccade::calib
