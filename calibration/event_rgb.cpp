#include "calibration/event_rgb.h"

#include <Eigen/Geometry>
#include <cmath>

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
  // The event corners carried to the RGB image by each transfer.
  std::vector<cv::Point3f> obj;
  for (const auto& c : board.corner_positions())
    obj.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), 0.f);
  std::vector<std::vector<cv::Point2f>> ev_corners, rgb_corners;
  for (size_t i = 0; i < ev.size(); ++i) ev_corners.push_back(ev[i].corners), rgb_corners.push_back(rgb[i].corners);
  auto transfer = EvaluateTransfers(out.rig(), ev_corners, rgb_corners, obj);
  if (!transfer.ok()) return transfer.status();
  out.transfer = *transfer;
  out.transfer_error_px = out.transfer.plane.rms_px;
  out.infinite_homography_error_px = out.transfer.infinite_homography.rms_px;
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
  d.reference_offset_us = b.rgb_time_offset_us;
  return d;
}

}  // namespace saccade::calib
