#include "calibration/event_rgb.h"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace saccade::calib {

Rig EventRgbResult::rig() const {
  Rig r;
  r.event_camera = stereo.first_camera;
  r.rgb_camera = stereo.second_camera;
  r.rgb_from_event = stereo.second_from_first;
  if (!poses.empty()) r.rgb_time_offset_us = poses.front().rgb_time_offset_us;
  return r;
}

Result<EventRgbResult> CalibrateEventRgb(std::vector<PosePair> poses, const CheckerboardOptions& board,
                                         const MonoOptions& options, const Progress& progress) {
  EventRgbResult out;
  out.poses = std::move(poses);
  std::vector<CornerView> ev, rgb;
  for (const auto& p : out.poses) {
    if (!p.event.found || !p.rgb.found) {
      out.unused.push_back(p.event.name);
      continue;
    }
    ev.push_back(p.event);
    rgb.push_back(p.rgb);
  }
  if (ev.size() < 3) {
    std::string list;
    for (const auto& n : out.unused) list += (list.empty() ? "" : ", ") + n;
    return Status::InvalidArgument(std::to_string(out.poses.size()) + " still poses found, " + std::to_string(ev.size()) +
                                   " with the board in both cameras (at least 3 needed)" +
                                   (list.empty() ? std::string() : "; without it: " + list) +
                                   ". Hold the rig still longer at each pose, and check the board size and the blink period.");
  }
  auto s = CalibrateStereo(ev, rgb, board, options, nullptr, progress);
  if (!s.ok()) return s.status();
  out.stereo = std::move(s).value();
  // Transfer of the event corners to the RGB image at the pattern's depth.
  const Rig rig = out.rig();
  const cv::Mat K1 = rig.event_camera.cv_K(), D1 = rig.event_camera.cv_dist();
  const cv::Mat K2 = rig.rgb_camera.cv_K(), D2 = rig.rgb_camera.cv_dist();
  const Eigen::Matrix3d R = rig.rgb_from_event.rotation;
  const Eigen::Vector3d t = rig.rgb_from_event.translation;
  std::vector<cv::Point3f> obj;
  for (const auto& c : board.corner_positions())
    obj.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), 0.f);
  double e_plane = 0, e_inf = 0;
  size_t n = 0;
  for (size_t i = 0; i < ev.size(); ++i) {
    cv::Vec3d rv, tv;
    cv::solvePnP(obj, ev[i].corners, K1, D1, rv, tv);
    cv::Mat Rb;
    cv::Rodrigues(rv, Rb);
    // The board plane in the event frame: n . X = d.
    const Eigen::Vector3d nrm(Rb.at<double>(0, 2), Rb.at<double>(1, 2), Rb.at<double>(2, 2));
    const double d = nrm.dot(Eigen::Vector3d(tv[0], tv[1], tv[2]));
    std::vector<cv::Point2f> und;
    cv::undistortPoints(ev[i].corners, und, K1, D1);  // normalised
    std::vector<cv::Point3f> plane_pts, inf_pts;
    for (const auto& u : und) {
      const Eigen::Vector3d ray(u.x, u.y, 1.0);
      const Eigen::Vector3d X = ray * (d / nrm.dot(ray));  // on the board
      const Eigen::Vector3d Xr = R * X + t;
      plane_pts.emplace_back(static_cast<float>(Xr.x()), static_cast<float>(Xr.y()), static_cast<float>(Xr.z()));
      const Eigen::Vector3d Ri = R * ray;  // the infinite homography: rotation only
      inf_pts.emplace_back(static_cast<float>(Ri.x()), static_cast<float>(Ri.y()), static_cast<float>(Ri.z()));
    }
    std::vector<cv::Point2f> p_plane, p_inf;
    const cv::Vec3d zero(0, 0, 0);
    cv::projectPoints(plane_pts, zero, zero, K2, D2, p_plane);
    cv::projectPoints(inf_pts, zero, zero, K2, D2, p_inf);
    for (size_t k = 0; k < p_plane.size(); ++k) {
      const cv::Point2f a = p_plane[k] - rgb[i].corners[k], b = p_inf[k] - rgb[i].corners[k];
      e_plane += a.dot(a);
      e_inf += b.dot(b);
      ++n;
    }
  }
  out.transfer_error_px = std::sqrt(e_plane / static_cast<double>(n));
  out.infinite_homography_error_px = std::sqrt(e_inf / static_cast<double>(n));
  return out;
}

RigDifference CompareRigs(const Rig& a, const Rig& b) {
  RigDifference d;
  const Eigen::AngleAxisd aa(a.rgb_from_event.rotation * b.rgb_from_event.rotation.transpose());
  d.rotation_deg = std::fabs(aa.angle()) * 180.0 / M_PI;
  d.translation_mm = (a.rgb_from_event.translation - b.rgb_from_event.translation).norm() * 1000.0;
  const auto pct = [](double x, double ref) { return 100.0 * (x - ref) / ref; };
  d.event_fx_percent = pct(a.event_camera.fx(), b.event_camera.fx());
  d.event_fy_percent = pct(a.event_camera.fy(), b.event_camera.fy());
  d.rgb_fx_percent = pct(a.rgb_camera.fx(), b.rgb_camera.fx());
  d.rgb_fy_percent = pct(a.rgb_camera.fy(), b.rgb_camera.fy());
  return d;
}

}  // namespace saccade::calib
