#include "calibration/calibrate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

#include "calibration/joint_refine.h"

namespace saccade::calib {

namespace {

std::vector<cv::Point3f> ObjectPoints(const CheckerboardOptions& board) {
  std::vector<cv::Point3f> p;
  for (const auto& c : board.corner_positions())
    p.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
  return p;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

CameraModel ToCamera(const cv::Mat& K, const cv::Mat& D, cv::Size size, DistortionModel model) {
  std::vector<double> coeffs;
  const size_t n = model == DistortionModel::kEquidistant ? 4 : 5;
  for (size_t i = 0; i < n && i < D.total(); ++i) coeffs.push_back(D.at<double>(static_cast<int>(i)));
  while (coeffs.size() < n) coeffs.push_back(0);
  return CameraModel(size.width, size.height, K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2),
                     K.at<double>(1, 2), model, coeffs);
}

// Standard deviations of the fisheye model's fx, fy, cx, cy, k1..k4 (OpenCV's
// fisheye calibration gives none): the Gauss-Newton covariance sigma^2 (J^T J)^-1
// over the intrinsics and every view's pose, J from fisheye::projectPoints, sigma^2
// the residual variance (as OpenCV's calibrateCamera computes its own).
std::vector<double> FisheyeIntrinsicsStd(const std::vector<std::vector<cv::Point3f>>& objects,
                                         const std::vector<std::vector<cv::Point2f>>& images,
                                         const std::vector<cv::Mat>& rv, const std::vector<cv::Mat>& tv,
                                         const cv::Mat& K, const cv::Mat& D) {
  constexpr int kIntr = 8;
  const int views = static_cast<int>(objects.size());
  const int params = kIntr + 6 * views;
  cv::Mat JtJ = cv::Mat::zeros(params, params, CV_64F);
  double sse = 0;
  int rows = 0;
  for (int v = 0; v < views; ++v) {
    std::vector<cv::Point3d> o(objects[v].begin(), objects[v].end());
    std::vector<cv::Point2d> proj;
    cv::Mat jac;  // 2N x 15: f(2), c(2), k(4), r(3), t(3), skew
    cv::fisheye::projectPoints(o, proj, rv[v], tv[v], K, D, 0, jac);
    cv::Mat J = cv::Mat::zeros(jac.rows, params, CV_64F);
    jac.colRange(0, kIntr).copyTo(J.colRange(0, kIntr));
    jac.colRange(kIntr, kIntr + 6).copyTo(J.colRange(kIntr + 6 * v, kIntr + 6 * v + 6));
    JtJ += J.t() * J;
    for (size_t i = 0; i < proj.size(); ++i) {
      const double dx = proj[i].x - images[v][i].x, dy = proj[i].y - images[v][i].y;
      sse += dx * dx + dy * dy;
    }
    rows += jac.rows;
  }
  if (rows <= params) return {};
  cv::Mat cov;
  if (cv::invert(JtJ, cov, cv::DECOMP_SVD) == 0) return {};
  const double sigma2 = sse / static_cast<double>(rows - params);
  std::vector<double> sd;
  for (int i = 0; i < kIntr; ++i) sd.push_back(std::sqrt(std::max(0.0, sigma2 * cov.at<double>(i, i))));
  return sd;
}

struct ViewError {
  double rms = 0, mean = 0, sum_sq = 0, sum = 0;
};

// RMS and mean of one view's reprojection errors (|e| per corner).
ViewError ViewErrors(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img, const cv::Vec3d& rvec,
                     const cv::Vec3d& tvec, const cv::Mat& K, const cv::Mat& D, DistortionModel model) {
  std::vector<cv::Point2f> proj;
  if (model == DistortionModel::kEquidistant) {
    std::vector<cv::Point3d> o(obj.begin(), obj.end());
    std::vector<cv::Point2d> pd;
    cv::fisheye::projectPoints(o, pd, rvec, tvec, K, D);
    proj.assign(pd.begin(), pd.end());
  } else {
    cv::projectPoints(obj, rvec, tvec, K, D, proj);
  }
  ViewError e;
  for (size_t i = 0; i < img.size(); ++i) {
    const cv::Point2f d = proj[i] - img[i];
    const double sq = static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y;
    e.sum_sq += sq;
    e.sum += std::sqrt(sq);
  }
  const double n = static_cast<double>(std::max<size_t>(img.size(), 1));
  e.rms = std::sqrt(e.sum_sq / n);
  e.mean = e.sum / n;
  return e;
}

Status CheckViews(const std::vector<CornerView>& views, const CheckerboardOptions& board, size_t used,
                  const std::vector<std::string>& skipped) {
  std::string list;
  for (const auto& s : skipped) list += (list.empty() ? "" : ", ") + s;
  if (used < 3)
    return Status::InvalidArgument("only " + std::to_string(used) + " of " + std::to_string(views.size()) +
                                   " views show the " + std::to_string(board.inner_cols) + "x" +
                                   std::to_string(board.inner_rows) + " board (at least 3 are needed)" +
                                   (list.empty() ? std::string() : "; no pattern in: " + list) +
                                   ". Check the board size (inner corners) and that the images show it whole.");
  return Status::Ok();
}

}  // namespace

double OutlierThreshold(const std::vector<double>& errors, double k, double floor_px) {
  if (errors.size() < 3) return std::numeric_limits<double>::infinity();
  const double med = Median(errors);
  std::vector<double> dev;
  for (double e : errors) dev.push_back(std::fabs(e - med));
  return std::max({med + k * 1.4826 * Median(dev), floor_px, 2 * med});
}

std::vector<std::string> OutlierViews(const std::vector<std::string>& names, const std::vector<double>& errors,
                                      double k, double floor_px) {
  std::vector<std::string> out;
  const double threshold = OutlierThreshold(errors, k, floor_px);
  for (size_t i = 0; i < errors.size(); ++i)
    if (errors[i] > threshold) out.push_back(names[i]);
  return out;
}

Status CheckModelOptions(const MonoOptions& opt) {
  if (opt.model != DistortionModel::kEquidistant) return Status::Ok();
  // OpenCV's fisheye model: fx, fy, cx, cy and k1..k4 of the angle; it has no
  // aspect-ratio constraint, no k3 of the radius and no tangential terms.
  std::string flags;
  if (opt.fix_k3) flags += " --fix-k3";
  if (opt.fix_aspect) flags += " --fix-aspect";
  if (opt.zero_tangential) flags += " --zero-tangential";
  if (flags.empty()) return Status::Ok();
  return Status::InvalidArgument("the equidistant model (k1..k4 of the angle) has no radial k3, aspect-ratio constraint "
                                 "or tangential terms to hold: leave out" + flags + ", or use --model radtan");
}

Result<MonoResult> CalibrateMono(const std::vector<CornerView>& views, const CheckerboardOptions& board,
                                 const MonoOptions& opt, std::vector<std::string>* skipped_out) {
  SACCADE_RETURN_IF_ERROR(board.Check());
  SACCADE_RETURN_IF_ERROR(CheckModelOptions(opt));
  const std::vector<cv::Point3f> obj = ObjectPoints(board);
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> images;
  MonoResult r;
  std::vector<std::string> skipped;
  cv::Size size;
  for (const auto& v : views) {
    if (!v.found || v.corners.size() != obj.size()) {
      skipped.push_back(v.name);
      continue;
    }
    if (size.area() == 0) size = v.image_size;
    if (v.image_size != size)
      return Status::InvalidArgument("view " + v.name + " is " + std::to_string(v.image_size.width) + "x" +
                                     std::to_string(v.image_size.height) + ", the others " + std::to_string(size.width) +
                                     "x" + std::to_string(size.height) + ": one camera's images must share a size");
    objects.push_back(obj);
    images.push_back(v.corners);
    r.views.push_back(v.name);
  }
  if (skipped_out) *skipped_out = skipped;
  SACCADE_RETURN_IF_ERROR(CheckViews(views, board, objects.size(), skipped));
  cv::Mat K, D;
  std::vector<cv::Mat> rv, tv;
  try {
    if (opt.model == DistortionModel::kEquidistant) {
      std::vector<std::vector<cv::Point3d>> od;
      std::vector<std::vector<cv::Point2d>> id;
      for (size_t i = 0; i < objects.size(); ++i) {
        od.emplace_back(objects[i].begin(), objects[i].end());
        id.emplace_back(images[i].begin(), images[i].end());
      }
      int flags = cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW;
      r.rms_px = cv::fisheye::calibrate(od, id, size, K, D, rv, tv, flags,
                                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-10));
      if (!K.empty() && cv::checkRange(K) && cv::checkRange(D))
        r.intrinsics_std = FisheyeIntrinsicsStd(objects, images, rv, tv, K, D);
    } else {
      int flags = 0;
      if (opt.fix_aspect) flags |= cv::CALIB_FIX_ASPECT_RATIO;
      if (opt.fix_k3) flags |= cv::CALIB_FIX_K3;
      if (opt.zero_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
      cv::Mat std_in, std_ex, per_view;
      r.rms_px = cv::calibrateCamera(objects, images, size, K, D, rv, tv, std_in, std_ex, per_view, flags);
      for (int i = 0; i < std_in.rows; ++i) r.intrinsics_std.push_back(std_in.at<double>(i));
    }
  } catch (const cv::Exception& e) {
    return Status::InvalidArgument(std::string("the calibration failed (degenerate views? all fronto-parallel or "
                                               "too few distinct poses): ") + e.what());
  }
  if (!std::isfinite(r.rms_px) || K.empty() || !cv::checkRange(K) || !cv::checkRange(D))
    return Status::InvalidArgument("the calibration did not converge (degenerate views: tilt the board in some of them)");
  r.camera = ToCamera(K, D, size, opt.model);
  double sum = 0;
  size_t corners = 0;
  for (size_t i = 0; i < objects.size(); ++i) {
    r.rvecs.emplace_back(rv[i]);
    r.tvecs.emplace_back(tv[i]);
    const ViewError e = ViewErrors(objects[i], images[i], r.rvecs.back(), r.tvecs.back(), K, D, opt.model);
    r.per_view_rms_px.push_back(e.rms);
    r.per_view_mean_px.push_back(e.mean);
    sum += e.sum;
    corners += images[i].size();
  }
  r.mean_px = corners ? sum / static_cast<double>(corners) : 0.0;
  r.outlier_views = OutlierViews(r.views, r.per_view_rms_px);
  return r;
}

Result<StereoResult> CalibrateStereo(const std::vector<CornerView>& first, const std::vector<CornerView>& second,
                                     const CheckerboardOptions& board, const MonoOptions& opt,
                                     std::vector<std::string>* skipped_out, const Progress& progress) {
  const auto stage = [&](double f, const char* name) { return progress.report(f, name); };
  const Status cancelled = Status::Cancelled("calibration cancelled");
  if (first.size() != second.size())
    return Status::InvalidArgument("the cameras have " + std::to_string(first.size()) + " and " +
                                   std::to_string(second.size()) + " views: stereo needs pairs");
  StereoResult s;
  if (!stage(0.0, "first camera")) return cancelled;
  auto m1 = CalibrateMono(first, board, opt);
  if (!m1.ok()) return Status::InvalidArgument("first camera: " + m1.status().message());
  if (!stage(0.3, "second camera")) return cancelled;
  auto m2 = CalibrateMono(second, board, opt);
  if (!m2.ok()) return Status::InvalidArgument("second camera: " + m2.status().message());
  s.first = std::move(m1).value();
  s.second = std::move(m2).value();
  const std::vector<cv::Point3f> obj = ObjectPoints(board);
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> p1, p2;
  std::vector<std::string> skipped;
  for (size_t i = 0; i < first.size(); ++i) {
    if (!first[i].found || !second[i].found) {
      skipped.push_back(first[i].name);
      continue;
    }
    objects.push_back(obj);
    p1.push_back(first[i].corners);
    p2.push_back(second[i].corners);
    // Same corner first in both views: the first-to-last corner directions of two
    // cameras looking the same way agree; opposite means one detector started at the other end.
    const cv::Point2f d1 = p1.back().back() - p1.back().front(), d2 = p2.back().back() - p2.back().front();
    if (d1.dot(d2) < 0) std::reverse(p2.back().begin(), p2.back().end());
    s.pairs.push_back(first[i].name);
  }
  if (skipped_out) *skipped_out = skipped;
  SACCADE_RETURN_IF_ERROR(CheckViews(first, board, objects.size(), skipped));
  cv::Mat K1 = s.first.camera.cv_K(), D1 = s.first.camera.cv_dist(), K2 = s.second.camera.cv_K(),
          D2 = s.second.camera.cv_dist();
  if (!stage(0.6, "stereo")) return cancelled;
  cv::Mat R, T, E, F, per_view;
  const cv::Size size = first.front().image_size;
  try {
    if (opt.model == DistortionModel::kEquidistant) {
      std::vector<std::vector<cv::Point3d>> od;
      std::vector<std::vector<cv::Point2d>> i1, i2;
      for (size_t i = 0; i < objects.size(); ++i) {
        od.emplace_back(objects[i].begin(), objects[i].end());
        i1.emplace_back(p1[i].begin(), p1[i].end());
        i2.emplace_back(p2[i].begin(), p2[i].end());
      }
      s.rms_px = cv::fisheye::stereoCalibrate(od, i1, i2, K1, D1, K2, D2, size, R, T, cv::fisheye::CALIB_FIX_INTRINSIC);
    } else {
      s.rms_px = cv::stereoCalibrate(objects, p1, p2, K1, D1, K2, D2, size, R, T, E, F, per_view, cv::CALIB_FIX_INTRINSIC);
    }
  } catch (const cv::Exception& e) {
    return Status::InvalidArgument(std::string("the stereo calibration failed: ") + e.what());
  }
  if (!std::isfinite(s.rms_px) || !cv::checkRange(R) || !cv::checkRange(T))
    return Status::InvalidArgument("the stereo calibration did not converge");
  s.opencv_rms_px = s.rms_px;
  // The start of each pair's pose: the board seen by the first camera.
  std::vector<cv::Vec3d> rv1(objects.size()), tv1(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) cv::solvePnP(objects[i], p1[i], K1, D1, rv1[i], tv1[i]);
  // With fewer pairs both cameras' distortion and principal points are poorly
  // determined together (MATLAB asks for 10-20 views): on a 6-pose rig the joint
  // fit moved the event camera's principal point 2.3 px from the truth and the
  // rotation from 0.23 to 0.77 degrees, so OpenCV's stereo result stands there.
  if (opt.model == DistortionModel::kRadTan && !opt.fix_aspect && objects.size() >= kMinJointPairs) {
    if (!stage(0.7, "joint refinement")) return cancelled;
    JointRefineOptions jo;
    jo.fix_k3 = opt.fix_k3;
    jo.zero_tangential = opt.zero_tangential;
    jo.weight_views = opt.weight_views;
    auto j = RefineStereoJoint(objects, p1, p2, K1, D1, K2, D2, R, T, rv1, tv1, jo);
    if (!j.ok()) return j.status();
    K1 = j->K1, D1 = j->D1, K2 = j->K2, D2 = j->D2, R = j->R, T = j->T;
    rv1 = j->rvecs, tv1 = j->tvecs;
    s.rms_px = j->rms_px;
    s.first_std = j->first_std;
    s.second_std = j->second_std;
    s.rotation_std_deg = j->rotation_std_deg;
    s.translation_std = j->translation_std;
    s.first_view_weights = j->first_view_weights;
    s.second_view_weights = j->second_view_weights;
    s.joint_refined = true;
    // The fundamental matrix of the refined rig: F = K2^-T [T]x R K1^-1.
    const cv::Mat Tx = (cv::Mat_<double>(3, 3) << 0, -T.at<double>(2), T.at<double>(1), T.at<double>(2), 0,
                        -T.at<double>(0), -T.at<double>(1), T.at<double>(0), 0);
    F = K2.inv().t() * Tx * R * K1.inv();
  }
  s.first_camera = ToCamera(K1, D1, size, opt.model);
  s.second_camera = ToCamera(K2, D2, second.front().image_size, opt.model);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) s.second_from_first.rotation(r, c) = R.at<double>(r, c);
    s.second_from_first.translation[r] = T.at<double>(r);
  }
  // Per pair: both cameras' views pooled, from each board pose seen by the first
  // camera (solvePnP) and the stereo extrinsics.
  double epi = 0;
  size_t epi_n = 0;
  for (size_t i = 0; i < objects.size(); ++i) {
    cv::Mat R1;
    cv::Rodrigues(rv1[i], R1);
    const cv::Mat R2 = R * R1, t2 = R * cv::Mat(tv1[i]) + T;
    cv::Vec3d rv2;
    cv::Rodrigues(R2, rv2);
    const double e1 = ViewErrors(objects[i], p1[i], rv1[i], tv1[i], K1, D1, opt.model).rms;
    const double e2 = ViewErrors(objects[i], p2[i], rv2, cv::Vec3d(t2.at<double>(0), t2.at<double>(1), t2.at<double>(2)),
                                 K2, D2, opt.model).rms;
    s.per_view_rms_px.push_back(std::sqrt(0.5 * (e1 * e1 + e2 * e2)));
    if (opt.model != DistortionModel::kEquidistant && !F.empty()) {
      std::vector<cv::Point2f> u1, u2;
      cv::undistortPoints(p1[i], u1, K1, D1, cv::noArray(), K1);
      cv::undistortPoints(p2[i], u2, K2, D2, cv::noArray(), K2);
      std::vector<cv::Vec3f> l1, l2;
      cv::computeCorrespondEpilines(u1, 1, F, l2);  // lines in image 2
      cv::computeCorrespondEpilines(u2, 2, F, l1);  // lines in image 1
      for (size_t k = 0; k < u1.size(); ++k) {
        const double d2 = std::fabs(l2[k][0] * u2[k].x + l2[k][1] * u2[k].y + l2[k][2]);
        const double d1 = std::fabs(l1[k][0] * u1[k].x + l1[k][1] * u1[k].y + l1[k][2]);
        epi += 0.5 * (d1 + d2);
        ++epi_n;
      }
    }
  }
  s.epipolar_px = epi_n ? epi / static_cast<double>(epi_n) : std::nan("");
  s.outlier_views = OutlierViews(s.pairs, s.per_view_rms_px);
  stage(1.0, "done");
  return s;
}

}  // namespace saccade::calib
