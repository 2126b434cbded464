#include "calibration/rig_files.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <fmt/format.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <opencv2/core.hpp>

#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"
#include "engine/core/opencv_text.h"
#include "calibration/matlab_rig.h"

namespace saccade::calib {

namespace {

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

cv::Mat Skew(const Eigen::Vector3d& t) {
  return (cv::Mat_<double>(3, 3) << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0);
}

cv::Mat ToCv(const Eigen::Matrix3d& m) {
  cv::Mat r(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = m(i, j);
  return r;
}

Status WriteOpenCv(const std::string& path, const Rig& rig) {
  std::string text;
  try {
    // Composed in memory, then written atomically: a failure keeps the previous file.
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return Status::IoError("cannot write " + path);
    const cv::Mat R = ToCv(rig.rgb_from_event.rotation);
    const Eigen::Vector3d& t = rig.rgb_from_event.translation;
    const cv::Mat T = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
    const cv::Mat E = Skew(t) * R;
    const cv::Mat F = rig.rgb_camera.cv_K().inv().t() * E * rig.event_camera.cv_K().inv();
    fs << "image_width1" << rig.event_camera.width() << "image_height1" << rig.event_camera.height();
    fs << "image_width2" << rig.rgb_camera.width() << "image_height2" << rig.rgb_camera.height();
    fs << "distortion_model1" << DistortionModelName(rig.event_camera.distortion_model());
    fs << "distortion_model2" << DistortionModelName(rig.rgb_camera.distortion_model());
    fs << "M1" << rig.event_camera.cv_K() << "D1" << rig.event_camera.cv_dist();
    fs << "M2" << rig.rgb_camera.cv_K() << "D2" << rig.rgb_camera.cv_dist();
    fs << "R" << R << "T" << T << "E" << E << "F" << F;
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    return Status::IoError("cannot write " + path + ": " + e.what());
  }
  return WriteFileAtomically(path, text);
}

Result<CameraModel> CameraFromCv(const cv::Mat& K, const cv::Mat& D, int w, int h, const std::string& model_name,
                                 const std::string& path, const std::string& which) {
  if (K.rows != 3 || K.cols != 3) return Status::InvalidArgument(path + ": " + which + " has no 3x3 camera matrix");
  DistortionModel model = DistortionModel::kRadTan;
  if (!model_name.empty()) {
    auto m = ParseDistortionModel(model_name);
    if (!m) return Status::InvalidArgument(path + ": unknown distortion model '" + model_name + "'");
    model = *m;
  }
  std::vector<double> c;
  for (size_t i = 0; i < D.total(); ++i) c.push_back(D.at<double>(static_cast<int>(i)));
  const size_t need = model == DistortionModel::kEquidistant ? 4 : model == DistortionModel::kNone ? 0 : 5;
  c.resize(need, 0.0);
  CameraModel cam(w, h, K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), model, c);
  SACCADE_RETURN_IF_ERROR(cam.Check());
  return cam;
}

Result<Rig> ReadOpenCv(const std::string& path) {
  // A rig's matrices are at most 4x4 (distortion 1x14).
  auto text = ReadCheckedOpenCvText(path, 16, 1 << 20, "rig file");
  if (!text.ok()) return text.status();
  try {
    cv::FileStorage fs(*text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return Status::InvalidArgument(path + ": not a readable OpenCV YAML file");
    cv::Mat M1, D1, M2, D2, R, T;
    fs["M1"] >> M1; fs["D1"] >> D1; fs["M2"] >> M2; fs["D2"] >> D2; fs["R"] >> R; fs["T"] >> T;
    if (M1.empty() || M2.empty() || R.empty() || T.empty())
      return Status::InvalidArgument(path + ": an OpenCV stereo file needs M1, D1, M2, D2, R and T");
    // Shapes first, in double: every lookup below relies on them.
    for (cv::Mat* m : {&M1, &D1, &M2, &D2, &R, &T})
      if (!m->empty()) m->convertTo(*m, CV_64F);
    if (M1.rows != 3 || M1.cols != 3 || M2.rows != 3 || M2.cols != 3 || R.rows != 3 || R.cols != 3 || T.total() != 3 ||
        M1.channels() != 1 || M2.channels() != 1 || R.channels() != 1 || T.channels() != 1 || D1.channels() > 1 ||
        D2.channels() > 1)
      return Status::InvalidArgument(path + ": M1, M2 and R must be 3x3, T 3x1 and D1, D2 single-channel");
    const auto num = [&](const char* k, int def) { return fs[k].empty() ? def : static_cast<int>(fs[k]); };
    const auto str = [&](const char* k) { return fs[k].empty() ? std::string() : static_cast<std::string>(fs[k]); };
    // Without sizes (as stereo_calib writes), twice the principal point.
    const int w1 = num("image_width1", static_cast<int>(std::lround(2 * M1.at<double>(0, 2) + 1)));
    const int h1 = num("image_height1", static_cast<int>(std::lround(2 * M1.at<double>(1, 2) + 1)));
    const int w2 = num("image_width2", static_cast<int>(std::lround(2 * M2.at<double>(0, 2) + 1)));
    const int h2 = num("image_height2", static_cast<int>(std::lround(2 * M2.at<double>(1, 2) + 1)));
    auto c1 = CameraFromCv(M1, D1, w1, h1, str("distortion_model1"), path, "M1");
    if (!c1.ok()) return c1.status();
    auto c2 = CameraFromCv(M2, D2, w2, h2, str("distortion_model2"), path, "M2");
    if (!c2.ok()) return c2.status();
    Rig rig;
    rig.event_camera = *c1;
    rig.rgb_camera = *c2;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) rig.rgb_from_event.rotation(i, j) = R.at<double>(i, j);
      rig.rgb_from_event.translation[i] = T.at<double>(i);
    }
    return rig;
  } catch (const std::exception& e) {  // cv::Exception, and the std exceptions of its parser
    return Status::InvalidArgument(path + ": not a readable OpenCV YAML file: " + e.what());
  }
}

YAML::Node KalibrCamera(const CameraModel& c) {
  YAML::Node n;
  n["camera_model"] = "pinhole";
  n["intrinsics"] = std::vector<double>{c.fx(), c.fy(), c.cx(), c.cy()};
  std::vector<double> d = c.distortion_coeffs();
  // Kalibr's radtan has no k3: WriteRigFile refits a camera with one first (FitRigToFormat).
  if (c.distortion_model() == DistortionModel::kRadTan) d.resize(4);
  n["distortion_model"] = c.distortion_model() == DistortionModel::kEquidistant ? "equidistant" : "radtan";
  n["distortion_coeffs"] = d.empty() ? std::vector<double>{0, 0, 0, 0} : d;
  n["resolution"] = std::vector<int>{c.width(), c.height()};
  for (YAML::Node v : {n["intrinsics"], n["distortion_coeffs"], n["resolution"]}) v.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

Status WriteKalibr(const std::string& path, const Rig& rig) {
  YAML::Node root;
  root["cam0"] = KalibrCamera(rig.event_camera);
  if (!rig.has_rgb()) {  // one camera: cam0 alone
    std::ostringstream f;
    f << root << "\n";
    return WriteFileAtomically(path, f.str());
  }
  YAML::Node cam1 = KalibrCamera(rig.rgb_camera);
  const Eigen::Matrix4d T = rig.rgb_from_event.matrix();
  YAML::Node rows;
  for (int i = 0; i < 4; ++i) {
    YAML::Node row;
    for (int j = 0; j < 4; ++j) row.push_back(T(i, j));
    row.SetStyle(YAML::EmitterStyle::Flow);
    rows.push_back(row);
  }
  cam1["T_cn_cnm1"] = rows;
  root["cam1"] = cam1;
  std::ostringstream f;
  f << root << "\n";
  return WriteFileAtomically(path, f.str());
}

Result<CameraModel> KalibrCameraFrom(const YAML::Node& n, const std::string& path, const std::string& name) {
  if (!n || !n["intrinsics"] || !n["resolution"])
    return Status::InvalidArgument(path + ": " + name + " needs intrinsics and resolution");
  const auto in = n["intrinsics"].as<std::vector<double>>();
  const auto res = n["resolution"].as<std::vector<int>>();
  if (in.size() != 4 || res.size() != 2) return Status::InvalidArgument(path + ": " + name + ": intrinsics [fu, fv, pu, pv] and resolution [w, h]");
  const std::string dm = n["distortion_model"] ? n["distortion_model"].as<std::string>() : "radtan";
  std::vector<double> d = n["distortion_coeffs"] ? n["distortion_coeffs"].as<std::vector<double>>() : std::vector<double>{};
  DistortionModel model;
  if (dm == "radtan") {
    model = DistortionModel::kRadTan;
    d.resize(5, 0.0);
  } else if (dm == "equidistant") {
    model = DistortionModel::kEquidistant;
    d.resize(4, 0.0);
  } else {
    return Status::InvalidArgument(path + ": " + name + ": distortion model '" + dm + "' is not radtan or equidistant");
  }
  CameraModel c(res[0], res[1], in[0], in[1], in[2], in[3], model, d);
  SACCADE_RETURN_IF_ERROR(c.Check());
  return c;
}

Result<Rig> ReadKalibr(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    auto c0 = KalibrCameraFrom(root["cam0"], path, "cam0");
    if (!c0.ok()) return c0.status();
    if (!root["cam1"]) {
      Rig alone;
      alone.event_camera = *c0;
      return alone;
    }
    auto c1 = KalibrCameraFrom(root["cam1"], path, "cam1");
    if (!c1.ok()) return c1.status();
    const YAML::Node T = root["cam1"]["T_cn_cnm1"];
    if (!T || T.size() < 3) return Status::InvalidArgument(path + ": cam1 needs T_cn_cnm1 (4x4)");
    Rig rig;
    rig.event_camera = *c0;
    rig.rgb_camera = *c1;
    for (int i = 0; i < 3; ++i) {
      const auto row = T[static_cast<size_t>(i)].as<std::vector<double>>();
      if (row.size() != 4) return Status::InvalidArgument(path + ": T_cn_cnm1 row " + std::to_string(i + 1) + " needs 4 numbers");
      for (int j = 0; j < 3; ++j) rig.rgb_from_event.rotation(i, j) = row[static_cast<size_t>(j)];
      rig.rgb_from_event.translation[i] = row[3];
    }
    return rig;
  } catch (const std::exception& e) {  // YAML::Exception and the std exceptions of conversions
    return Status::InvalidArgument(path + ": not a readable Kalibr camchain: " + e.what());
  }
}

}  // namespace

Result<RigFormat> RigFormatOf(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  if (EndsWith(name, ".json")) return RigFormat::kSaccadeJson;
  if (EndsWith(name, ".yaml") || EndsWith(name, ".yml"))
    return name.find("camchain") != std::string::npos ? RigFormat::kKalibrCamchain : RigFormat::kOpenCvYaml;
  return Status::InvalidArgument("rig file " + path + ": use .json (Saccade), .yml / .yaml (OpenCV) or *camchain*.yaml (Kalibr)");
}

namespace {

// k1 k2 p1 p2 that best reproduce `c`'s pixels with k3 = 0: for each grid pixel
// u, its ray's normalised point (x, y) and the distorted normalised target
// ((u - c) / f); radtan is linear in its coefficients given (x, y).
FormatFit RefitWithoutK3(const CameraModel& c, const std::string& name) {
  FormatFit fit;
  fit.camera = name;
  fit.fitted = c;
  const auto& d = c.distortion_coeffs();
  if (c.distortion_model() != DistortionModel::kRadTan || d.size() < 5 || d[4] == 0.0) return fit;
  fit.refitted = true;
  std::vector<Eigen::Vector2d> xy, target;
  // Every 16th pixel, and the last row and column (the corners, where k3 matters most).
  const auto grid = [](int n) {
    std::vector<int> g;
    for (int i = 0; i < n - 1; i += 16) g.push_back(i);
    g.push_back(n - 1);
    return g;
  };
  for (int v : grid(c.height()))
    for (int u : grid(c.width())) {
      const Eigen::Vector2d px(u, v);
      const Eigen::Vector3d ray = c.unproject(px);
      if (!(ray.z() > 0) || !ray.allFinite()) continue;
      xy.emplace_back(ray.x() / ray.z(), ray.y() / ray.z());
      target.emplace_back((px.x() - c.cx()) / c.fx(), (px.y() - c.cy()) / c.fy());
    }
  Eigen::MatrixXd A(2 * xy.size(), 4);
  Eigen::VectorXd b(2 * xy.size());
  for (size_t i = 0; i < xy.size(); ++i) {
    const double x = xy[i].x(), y = xy[i].y(), r2 = x * x + y * y;
    A.row(2 * i) << x * r2, x * r2 * r2, 2 * x * y, r2 + 2 * x * x;
    A.row(2 * i + 1) << y * r2, y * r2 * r2, r2 + 2 * y * y, 2 * x * y;
    b(2 * i) = target[i].x() - x;
    b(2 * i + 1) = target[i].y() - y;
  }
  const Eigen::Vector4d k = A.colPivHouseholderQr().solve(b);
  fit.fitted = CameraModel(c.width(), c.height(), c.fx(), c.fy(), c.cx(), c.cy(), DistortionModel::kRadTan,
                           {k[0], k[1], k[2], k[3], 0.0});
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < xy.size(); ++i) {
    const auto p = fit.fitted.project(Eigen::Vector3d(xy[i].x(), xy[i].y(), 1.0));
    if (!p) continue;
    const Eigen::Vector2d truth(target[i].x() * c.fx() + c.cx(), target[i].y() * c.fy() + c.cy());
    const double e = (*p - truth).norm();
    sum += e * e;
    fit.max_px = std::max(fit.max_px, e);
    ++n;
  }
  fit.rms_px = n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
  return fit;
}

std::string Px(double v) { return fmt::format("{:.3g}", v); }

}  // namespace

std::vector<FormatFit> FitRigToFormat(const Rig& rig, RigFormat format) {
  std::vector<FormatFit> out;
  const auto as_is = [](const CameraModel& c, const std::string& name) {
    FormatFit f;
    f.camera = name;
    f.fitted = c;
    return f;
  };
  for (int i = 0; i < (rig.has_rgb() ? 2 : 1); ++i) {
    const CameraModel& c = i == 0 ? rig.event_camera : rig.rgb_camera;
    const std::string name = i == 0 ? "cam0 (event or left)" : "cam1 (RGB or right)";
    out.push_back(format == RigFormat::kKalibrCamchain ? RefitWithoutK3(c, name) : as_is(c, name));
    out.back().index = i;
  }
  return out;
}

Status WriteRigFile(const std::string& path, const Rig& rig, std::vector<std::string>* notes) {
  auto f = RigFormatOf(path);
  if (!f.ok()) return f.status();
  if (!rig.has_rgb() && *f == RigFormat::kOpenCvYaml)
    return Status::InvalidArgument(path + ": an OpenCV stereo file holds two cameras; write an event camera alone to a "
                                          ".json (Saccade) or a *camchain.yaml (Kalibr) file");
  Rig written = rig;
  const std::vector<FormatFit> fits = FitRigToFormat(rig, *f);
  for (const FormatFit& fit : fits) {
    if (!fit.refitted) continue;
    const bool first = fit.index == 0;
    const double k3 = (first ? rig.event_camera : rig.rgb_camera).distortion_coeffs()[4];
    if (fit.max_px > kMaxFormatRefitPx)
      return Status::InvalidArgument(
          path + ": Kalibr's radtan model has no k3, and " + fit.camera + " has k3 = " + Px(k3) + ", which" +
          " cannot be dropped: the best four-coefficient model is " + Px(fit.rms_px) + " px RMS and up to " +
          Px(fit.max_px) + " px from the calibrated one. Calibrate with --fix-k3 (the wizard: Fix k3) for Kalibr, or "
          "write a .json or OpenCV .yaml file, which keep k3");
    (first ? written.event_camera : written.rgb_camera) = fit.fitted;
    if (notes)
      notes->push_back("Kalibr's radtan has no k3: " + fit.camera + " (k3 = " + Px(k3) +
                       ") was refitted to k1 k2 p1 p2 over its sensor, " + Px(fit.rms_px) + " px RMS and at most " +
                       Px(fit.max_px) + " px from the calibrated model");
  }
  switch (*f) {
    case RigFormat::kSaccadeJson: return WriteRigJson(path, written);
    case RigFormat::kOpenCvYaml: return WriteOpenCv(path, written);
    case RigFormat::kKalibrCamchain: return WriteKalibr(path, written);
  }
  return Status::Ok();
}

Result<Rig> ReadRigFile(const std::string& path) {
  auto f = RigFormatOf(path);
  if (!f.ok()) return f.status();
  switch (*f) {
    case RigFormat::kSaccadeJson: {
      // A MATLAB stereoParameters export is JSON too: told apart by its fields.
      auto j = ReadJsonFile(path);
      if (j.ok() && IsMatlabStereoJson(*j)) return RigFromMatlabJson(*j, path);
      return ReadRigJson(path);
    }
    case RigFormat::kOpenCvYaml: return ReadOpenCv(path);
    case RigFormat::kKalibrCamchain: return ReadKalibr(path);
  }
  return Status::InvalidArgument(path);
}

}  // namespace saccade::calib
