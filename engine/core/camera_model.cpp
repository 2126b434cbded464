#include "engine/core/camera_model.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

namespace saccade {

namespace {
// Equidistant model: theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8).
double ThetaDistorted(const std::vector<double>& k, double th) {
  const double t2 = th * th;
  return th * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

// Inverse of ThetaDistorted by Newton iterations.
double SolveTheta(const std::vector<double>& k, double thd) {
  double th = thd;
  for (int it = 0; it < 50; ++it) {
    const double t2 = th * th;
    const double dg = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
    const double step = (ThetaDistorted(k, th) - thd) / dg;
    th -= step;
    if (std::abs(step) < 1e-16) break;
  }
  return th;
}

size_t CoeffCount(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone: return 0;
    case DistortionModel::kRadTan: return 5;
    case DistortionModel::kEquidistant: return 4;
  }
  return 0;
}
}  // namespace

const char* DistortionModelName(DistortionModel m) {
  switch (m) {
    case DistortionModel::kNone: return "none";
    case DistortionModel::kRadTan: return "radtan";
    case DistortionModel::kEquidistant: return "equidistant";
  }
  return "none";
}

std::optional<DistortionModel> ParseDistortionModel(const std::string& name) {
  if (name == "none" || name == "pinhole") return DistortionModel::kNone;
  if (name == "radtan" || name == "plumb_bob" || name == "radial-tangential") return DistortionModel::kRadTan;
  if (name == "equidistant" || name == "fisheye" || name == "kannala_brandt") return DistortionModel::kEquidistant;
  return std::nullopt;
}

CameraModel::CameraModel(int width, int height, double fx, double fy, double cx, double cy,
                         DistortionModel model, std::vector<double> coeffs)
    : width_(width), height_(height), fx_(fx), fy_(fy), cx_(cx), cy_(cy), model_(model),
      coeffs_(std::move(coeffs)) {
  // radtan accepts 4 coefficients (k3 = 0), as OpenCV does.
  if (model_ == DistortionModel::kRadTan && coeffs_.size() == 4) coeffs_.push_back(0.0);
  if (model_ != DistortionModel::kNone && coeffs_.empty()) coeffs_.assign(CoeffCount(model_), 0.0);
}

CameraModel CameraModel::Ideal(int width, int height, double focal_px) {
  return CameraModel(width, height, focal_px, focal_px, (width - 1) * 0.5, (height - 1) * 0.5);
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d k;
  k << fx_, 0, cx_, 0, fy_, cy_, 0, 0, 1;
  return k;
}

Status CameraModel::Check() const {
  if (width_ <= 0 || height_ <= 0)
    return Status::InvalidArgument("camera size " + std::to_string(width_) + "x" + std::to_string(height_) +
                                   " must be positive");
  if (!(fx_ > 0) || !(fy_ > 0) || !std::isfinite(fx_) || !std::isfinite(fy_))
    return Status::InvalidArgument("focal lengths must be positive and finite");
  if (!std::isfinite(cx_) || !std::isfinite(cy_)) return Status::InvalidArgument("principal point must be finite");
  if (coeffs_.size() != CoeffCount(model_))
    return Status::InvalidArgument(std::string(DistortionModelName(model_)) + " distortion takes " +
                                   std::to_string(CoeffCount(model_)) + " coefficients, got " +
                                   std::to_string(coeffs_.size()));
  for (double c : coeffs_)
    if (!std::isfinite(c)) return Status::InvalidArgument("distortion coefficients must be finite");
  return Status::Ok();
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& p) const {
  const double x = p.x(), y = p.y();
  switch (model_) {
    case DistortionModel::kNone: return p;
    case DistortionModel::kRadTan: {
      const double k1 = coeffs_[0], k2 = coeffs_[1], p1 = coeffs_[2], p2 = coeffs_[3], k3 = coeffs_[4];
      const double r2 = x * x + y * y;
      const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
      return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
              y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
    }
    case DistortionModel::kEquidistant: {
      const double r = std::sqrt(x * x + y * y);
      if (r < 1e-15) return p;
      return p * (ThetaDistorted(coeffs_, std::atan(r)) / r);
    }
  }
  return p;
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& pd) const {
  switch (model_) {
    case DistortionModel::kNone: return pd;
    case DistortionModel::kRadTan: {
      // Newton on f(p) = distort(p) - pd with the analytic 2x2 Jacobian.
      const double k1 = coeffs_[0], k2 = coeffs_[1], p1 = coeffs_[2], p2 = coeffs_[3], k3 = coeffs_[4];
      Eigen::Vector2d p = pd;
      for (int it = 0; it < 50; ++it) {
        const double x = p.x(), y = p.y();
        const double r2 = x * x + y * y;
        const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
        const double dradial = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // d radial / d r2
        const Eigen::Vector2d f = distort(p) - pd;
        Eigen::Matrix2d J;
        J(0, 0) = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x;
        J(0, 1) = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
        J(1, 0) = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
        J(1, 1) = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x;
        const Eigen::Vector2d step = J.partialPivLu().solve(f);
        p -= step;
        if (step.squaredNorm() < 1e-30) break;
      }
      return p;
    }
    case DistortionModel::kEquidistant: {
      const double thd = pd.norm();
      if (thd < 1e-15) return pd;
      return pd * (std::tan(SolveTheta(coeffs_, thd)) / thd);
    }
  }
  return pd;
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& P) const {
  Eigen::Vector2d d;
  if (model_ == DistortionModel::kEquidistant) {
    const double r = std::hypot(P.x(), P.y());
    if (r < 1e-300) {
      if (P.z() <= 0) return std::nullopt;
      d = Eigen::Vector2d::Zero();
    } else {
      d = Eigen::Vector2d(P.x(), P.y()) * (ThetaDistorted(coeffs_, std::atan2(r, P.z())) / r);
    }
  } else {
    if (P.z() <= 0) return std::nullopt;
    d = distort(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z()));
  }
  return Eigen::Vector2d(fx_ * d.x() + cx_, fy_ * d.y() + cy_);
}

Eigen::Vector3d CameraModel::unproject(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d d((px.x() - cx_) / fx_, (px.y() - cy_) / fy_);
  if (model_ == DistortionModel::kEquidistant) {
    // Solve for theta directly so rays beyond 90 degrees come back right.
    const double thd = d.norm();
    if (thd < 1e-15) return Eigen::Vector3d(0, 0, 1);
    const double th = SolveTheta(coeffs_, thd);
    const Eigen::Vector2d dir = d / thd;
    return Eigen::Vector3d(std::sin(th) * dir.x(), std::sin(th) * dir.y(), std::cos(th));
  }
  const Eigen::Vector2d u = undistort(d);
  return Eigen::Vector3d(u.x(), u.y(), 1.0).normalized();
}

Eigen::Vector2d CameraModel::undistort_pixel(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d u = undistort(Eigen::Vector2d((px.x() - cx_) / fx_, (px.y() - cy_) / fy_));
  return {fx_ * u.x() + cx_, fy_ * u.y() + cy_};
}

std::vector<Eigen::Vector2d> CameraModel::undistort_pixels(const std::vector<Eigen::Vector2d>& pixels) const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(pixels.size());
  for (const auto& p : pixels) out.push_back(undistort_pixel(p));
  return out;
}

cv::Mat CameraModel::cv_K() const {
  cv::Mat k;
  cv::eigen2cv(K(), k);
  return k;
}

cv::Mat CameraModel::cv_dist() const {
  cv::Mat d(1, static_cast<int>(coeffs_.size()), CV_64F);
  for (size_t i = 0; i < coeffs_.size(); ++i) d.at<double>(0, static_cast<int>(i)) = coeffs_[i];
  return d;
}

void CameraModel::undistortion_maps(cv::Mat* map_x, cv::Mat* map_y,
                                    const std::optional<Eigen::Matrix3d>& new_K) const {
  SACCADE_CHECK(map_x != nullptr && map_y != nullptr);
  cv::Mat nk;
  cv::eigen2cv(new_K ? *new_K : K(), nk);
  const cv::Size size(width_, height_);
  if (model_ == DistortionModel::kEquidistant) {
    cv::fisheye::initUndistortRectifyMap(cv_K(), cv_dist(), cv::Mat(), nk, size, CV_32FC1, *map_x, *map_y);
  } else {
    cv::initUndistortRectifyMap(cv_K(), model_ == DistortionModel::kNone ? cv::Mat() : cv_dist(), cv::Mat(), nk,
                                size, CV_32FC1, *map_x, *map_y);
  }
}

bool operator==(const CameraModel& a, const CameraModel& b) {
  return a.width_ == b.width_ && a.height_ == b.height_ && a.fx_ == b.fx_ && a.fy_ == b.fy_ &&
         a.cx_ == b.cx_ && a.cy_ == b.cy_ && a.model_ == b.model_ && a.coeffs_ == b.coeffs_;
}

RigidTransform RigidTransform::inverse() const {
  RigidTransform t;
  t.rotation = rotation.transpose();
  t.translation = -(t.rotation * translation);
  return t;
}

RigidTransform RigidTransform::operator*(const RigidTransform& o) const {
  RigidTransform t;
  t.rotation = rotation * o.rotation;
  t.translation = rotation * o.translation + translation;
  return t;
}

Eigen::Matrix4d RigidTransform::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

void to_json(nlohmann::json& j, const CameraModel& c) {
  j = nlohmann::json{{"width", c.width()},
                     {"height", c.height()},
                     {"intrinsics", {c.fx(), c.fy(), c.cx(), c.cy()}},
                     {"distortion_model", DistortionModelName(c.distortion_model())},
                     {"distortion_coeffs", c.distortion_coeffs()}};
}

Result<CameraModel> CameraModelFromJson(const nlohmann::json& j) {
  try {
    if (!j.is_object()) return Status::BadInput("camera: expected a JSON object");
    for (const char* key : {"width", "height", "intrinsics"})
      if (!j.contains(key)) return Status::BadInput(std::string("camera: missing key '") + key + "'");
    const auto intr = j.at("intrinsics").get<std::vector<double>>();
    if (intr.size() != 4) return Status::BadInput("camera: 'intrinsics' must be [fx, fy, cx, cy]");
    DistortionModel model = DistortionModel::kNone;
    if (j.contains("distortion_model")) {
      const auto name = j.at("distortion_model").get<std::string>();
      const auto m = ParseDistortionModel(name);
      if (!m) return Status::BadInput("camera: unknown distortion_model '" + name + "' (radtan, equidistant, none)");
      model = *m;
    }
    std::vector<double> coeffs;
    if (j.contains("distortion_coeffs")) coeffs = j.at("distortion_coeffs").get<std::vector<double>>();
    CameraModel c(j.at("width").get<int>(), j.at("height").get<int>(), intr[0], intr[1], intr[2], intr[3], model,
                  coeffs);
    const Status st = c.Check();
    if (!st.ok()) return Status::BadInput("camera: " + st.message());
    return c;
  } catch (const nlohmann::json::exception& e) {
    return Status::BadInput(std::string("camera: ") + e.what());
  }
}

}  // namespace saccade
