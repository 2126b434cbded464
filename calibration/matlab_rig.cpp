#include "calibration/matlab_rig.h"

#include <cmath>
#include <vector>

namespace saccade::calib {

namespace {

// A numeric array of `n` values (a MATLAB row or column), or an error naming it.
Status Numbers(const nlohmann::json& j, const char* key, size_t min_n, size_t max_n,
               std::vector<double>* out, const std::string& where) {
  if (!j.contains(key)) return Status::BadInput(where + ": no " + key);
  const nlohmann::json& v = j[key];
  out->clear();
  if (v.is_number())
    out->push_back(v.get<double>());
  else if (v.is_array())
    for (const auto& x : v) {
      if (!x.is_number())
        return Status::BadInput(where + ": " + key + " holds something other than numbers");
      out->push_back(x.get<double>());
    }
  if (out->size() < min_n || out->size() > max_n)
    return Status::BadInput(
        where + ": " + key + " has " + std::to_string(out->size()) + " numbers, " +
        (min_n == max_n ? std::to_string(min_n)
                        : std::to_string(min_n) + " to " + std::to_string(max_n)) +
        " expected");
  for (double x : *out)
    if (!std::isfinite(x)) return Status::BadInput(where + ": " + key + " is not finite");
  return Status::Ok();
}

// A 3x3 matrix as MATLAB's jsonencode writes it: an array of three rows.
Status Matrix3(const nlohmann::json& j, const char* key, Eigen::Matrix3d* m,
               const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
    return Status::BadInput(where + ": " + key + " must be a 3x3 matrix (three rows)");
  for (int r = 0; r < 3; ++r) {
    std::vector<double> row;
    nlohmann::json holder = {{"row", j[key][static_cast<size_t>(r)]}};
    SACCADE_RETURN_IF_ERROR(
        Numbers(holder, "row", 3, 3, &row, where + ": " + key + " row " + std::to_string(r + 1)));
    for (int c = 0; c < 3; ++c) (*m)(r, c) = row[static_cast<size_t>(c)];
  }
  return Status::Ok();
}

Result<CameraModel> Camera(const nlohmann::json& root, const char* key, const std::string& path) {
  const std::string where = path + ": " + key;
  if (!root.contains(key) || !root[key].is_object()) return Status::BadInput(path + ": no " + key);
  const nlohmann::json& c = root[key];
  Eigen::Matrix3d K;
  if (c.contains("K")) {
    SACCADE_RETURN_IF_ERROR(Matrix3(c, "K", &K, where));
  } else {
    Eigen::Matrix3d Kt;  // IntrinsicMatrix: K transposed
    SACCADE_RETURN_IF_ERROR(Matrix3(c, "IntrinsicMatrix", &Kt, where));
    K = Kt.transpose();
  }
  if (std::fabs(K(0, 1)) > 1e-9)
    return Status::BadInput(
        where + ": the camera has skew (" + std::to_string(K(0, 1)) +
        "), which OpenCV's and Saccade's pinhole model lack: calibrate without EstimateSkew");
  std::vector<double> radial, tangential, size;
  SACCADE_RETURN_IF_ERROR(Numbers(c, "RadialDistortion", 2, 3, &radial, where));
  if (c.contains("TangentialDistortion"))
    SACCADE_RETURN_IF_ERROR(Numbers(c, "TangentialDistortion", 2, 2, &tangential, where));
  else
    tangential = {0, 0};
  SACCADE_RETURN_IF_ERROR(Numbers(c, "ImageSize", 2, 2, &size, where));  // [rows, columns]
  const double k3 = radial.size() > 2 ? radial[2] : 0.0;
  CameraModel cam(static_cast<int>(std::lround(size[1])), static_cast<int>(std::lround(size[0])),
                  K(0, 0), K(1, 1), K(0, 2) - 1.0, K(1, 2) - 1.0, DistortionModel::kRadTan,
                  {radial[0], radial[1], tangential[0], tangential[1], k3});
  if (Status st = cam.Check(); !st.ok()) return Status::BadInput(where + ": " + st.message());
  return cam;
}

double MetresPer(const std::string& units) {
  if (units == "millimeters" || units == "mm") return 1e-3;
  if (units == "centimeters" || units == "cm") return 1e-2;
  return 1.0;
}

}  // namespace

bool IsMatlabStereoJson(const nlohmann::json& j) {
  return j.is_object() && j.contains("CameraParameters1") && j.contains("CameraParameters2");
}

Result<Rig> RigFromMatlabJson(const nlohmann::json& j, const std::string& path) {
  if (!IsMatlabStereoJson(j))
    return Status::BadInput(
        path +
        ": not a MATLAB stereoParameters structure (no CameraParameters1 / CameraParameters2)");
  Rig rig;
  auto c1 = Camera(j, "CameraParameters1", path);
  if (!c1.ok()) return c1.status();
  auto c2 = Camera(j, "CameraParameters2", path);
  if (!c2.ok()) return c2.status();
  rig.event_camera = *c1;
  rig.rgb_camera = *c2;
  Eigen::Matrix3d R;
  std::vector<double> t;
  SACCADE_RETURN_IF_ERROR(Matrix3(j, "RotationOfCamera2", &R, path));
  SACCADE_RETURN_IF_ERROR(Numbers(j, "TranslationOfCamera2", 3, 3, &t, path));
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    return Status::BadInput(path + ": RotationOfCamera2 is not a rotation");
  // WorldUnits: at the top or in the cameras' structures; MATLAB's default is millimetres.
  std::string units = "millimeters";
  for (const nlohmann::json* o : {&j, &j["CameraParameters1"]})
    if (o->contains("WorldUnits") && (*o)["WorldUnits"].is_string())
      units = (*o)["WorldUnits"].get<std::string>();
  const double scale = MetresPer(units);
  rig.rgb_from_event.rotation = R.transpose();
  rig.rgb_from_event.translation = Eigen::Vector3d(t[0], t[1], t[2]) * scale;
  return rig;
}

}  // namespace saccade::calib
