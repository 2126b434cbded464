#include "calibration/paper001_transfer.h"

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace saccade::calib {

namespace {

Eigen::Matrix3d ToEigen(const cv::Mat& m) {
  Eigen::Matrix3d e;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) e(i, j) = m.at<double>(i, j);
  return e;
}

struct Accumulator {
  double sum = 0, sum_sq = 0;
  size_t n = 0;
  void add(const cv::Point2d& d) {
    const double e2 = d.x * d.x + d.y * d.y;
    sum += std::sqrt(e2);
    sum_sq += e2;
    ++n;
  }
  TransferError result() const {
    TransferError t;
    if (n) t.mean_px = sum / static_cast<double>(n), t.rms_px = std::sqrt(sum_sq / static_cast<double>(n));
    return t;
  }
};

}  // namespace

Eigen::Matrix3d PlanarExtrinsics(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d e;
  for (int i = 0; i < 3; ++i) {
    e(i, 0) = R.at<double>(i, 0);
    e(i, 1) = R.at<double>(i, 1);
    e(i, 2) = tvec[i];
  }
  return e;
}

Result<Paper001Matrix> Paper001AverageMatrix(const std::vector<Eigen::Matrix3d>& ev, const std::vector<Eigen::Matrix3d>& rgb) {
  if (ev.size() != rgb.size() || ev.empty())
    return Status::InvalidArgument("paper 001's matrix needs the same number (at least one) of views of both cameras");
  std::vector<Eigen::Matrix3d> ratios;
  for (size_t i = 0; i < ev.size(); ++i) {
    Eigen::FullPivLU<Eigen::Matrix3d> lu(ev[i]);
    if (!lu.isInvertible()) return Status::InvalidArgument("view " + std::to_string(i + 1) + ": singular event extrinsics");
    ratios.push_back(rgb[i] * lu.inverse());  // Eq. 4: [R t]_rgb / [R t]_event
  }
  Paper001Matrix m;
  m.views = static_cast<int>(ratios.size());
  m.mean.setZero();
  for (const auto& r : ratios) m.mean += r;
  m.mean /= static_cast<double>(ratios.size());
  m.std.setZero();
  if (ratios.size() > 1) {
    for (const auto& r : ratios) m.std += (r - m.mean).cwiseAbs2();
    m.std = (m.std / static_cast<double>(ratios.size() - 1)).cwiseSqrt();
  }
  return m;
}

cv::Point2d Paper001Transfer(const Eigen::Matrix3d& K_rgb, const Eigen::Matrix3d& M, const Eigen::Matrix3d& K_event,
                             const cv::Point2d& px, bool normalise) {
  const Eigen::Vector3d v = K_rgb * M * K_event.inverse() * Eigen::Vector3d(px.x, px.y, 1.0);
  if (normalise) return {v.x() / v.z(), v.y() / v.z()};
  return {v.x(), v.y()};  // s1 / s2 = 1 (Eq. 6)
}

Result<TransferFigures> EvaluateTransfers(const Rig& rig, const std::vector<std::vector<cv::Point2f>>& ev,
                                          const std::vector<std::vector<cv::Point2f>>& rgb,
                                          const std::vector<cv::Point3f>& obj) {
  if (ev.size() != rgb.size() || ev.empty()) return Status::InvalidArgument("the transfers need pairs of corner views");
  const cv::Mat K1 = rig.event_camera.cv_K(), D1 = rig.event_camera.cv_dist();
  const cv::Mat K2 = rig.rgb_camera.cv_K(), D2 = rig.rgb_camera.cv_dist();
  const Eigen::Matrix3d R = rig.rgb_from_event.rotation;
  const Eigen::Vector3d t = rig.rgb_from_event.translation;
  // Each camera's own pose of the board in each view (MATLAB's per-camera extrinsics).
  std::vector<Eigen::Matrix3d> e_ev, e_rgb;
  std::vector<cv::Vec3d> rv_ev, tv_ev;
  for (size_t i = 0; i < ev.size(); ++i) {
    cv::Vec3d r1, t1, r2, t2;
    if (!cv::solvePnP(obj, ev[i], K1, D1, r1, t1) || !cv::solvePnP(obj, rgb[i], K2, D2, r2, t2))
      return Status::Failure("pair " + std::to_string(i + 1) + ": the board's pose could not be solved");
    e_ev.push_back(PlanarExtrinsics(r1, t1));
    e_rgb.push_back(PlanarExtrinsics(r2, t2));
    rv_ev.push_back(r1);
    tv_ev.push_back(t1);
  }
  auto matrix = Paper001AverageMatrix(e_ev, e_rgb);
  if (!matrix.ok()) return matrix.status();
  TransferFigures f;
  f.matrix = *matrix;
  const Eigen::Matrix3d Kr = ToEigen(K2), Ke = ToEigen(K1);
  Accumulator paper, paper_norm, plane, inf;
  for (size_t i = 0; i < ev.size(); ++i) {
    cv::Mat Rb;
    cv::Rodrigues(rv_ev[i], Rb);
    // The board plane in the event frame: n . X = d.
    const Eigen::Vector3d nrm(Rb.at<double>(0, 2), Rb.at<double>(1, 2), Rb.at<double>(2, 2));
    const double d = nrm.dot(Eigen::Vector3d(tv_ev[i][0], tv_ev[i][1], tv_ev[i][2]));
    std::vector<cv::Point2f> und;
    cv::undistortPoints(ev[i], und, K1, D1);  // normalised
    std::vector<cv::Point3f> plane_pts, inf_pts;
    for (const auto& u : und) {
      const Eigen::Vector3d ray(u.x, u.y, 1.0);
      const Eigen::Vector3d Xr = R * (ray * (d / nrm.dot(ray))) + t;  // through the board
      plane_pts.emplace_back(static_cast<float>(Xr.x()), static_cast<float>(Xr.y()), static_cast<float>(Xr.z()));
      const Eigen::Vector3d Ri = R * ray;  // rotation only
      inf_pts.emplace_back(static_cast<float>(Ri.x()), static_cast<float>(Ri.y()), static_cast<float>(Ri.z()));
    }
    std::vector<cv::Point2f> p_plane, p_inf;
    const cv::Vec3d zero(0, 0, 0);
    cv::projectPoints(plane_pts, zero, zero, K2, D2, p_plane);
    cv::projectPoints(inf_pts, zero, zero, K2, D2, p_inf);
    for (size_t k = 0; k < ev[i].size(); ++k) {
      const cv::Point2d target(rgb[i][k].x, rgb[i][k].y), src(ev[i][k].x, ev[i][k].y);
      plane.add(cv::Point2d(p_plane[k].x, p_plane[k].y) - target);
      inf.add(cv::Point2d(p_inf[k].x, p_inf[k].y) - target);
      paper.add(Paper001Transfer(Kr, f.matrix.mean, Ke, src) - target);
      paper_norm.add(Paper001Transfer(Kr, f.matrix.mean, Ke, src, true) - target);
      ++f.corners;
    }
  }
  f.paper001 = paper.result();
  f.paper001_normalised = paper_norm.result();
  f.plane = plane.result();
  f.infinite_homography = inf.result();
  return f;
}

}  // namespace saccade::calib
