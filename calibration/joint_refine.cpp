#include "calibration/joint_refine.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <opencv2/calib3d.hpp>

namespace saccade::calib {

namespace {

// OpenCV's pinhole + radtan projection of a point in camera coordinates.
template <typename T>
void Project(const T* in, const T* p, T* uv) {
  const T x = p[0] / p[2], y = p[1] / p[2];
  const T r2 = x * x + y * y;
  const T radial = T(1) + in[4] * r2 + in[5] * r2 * r2 + in[8] * r2 * r2 * r2;
  const T xd = x * radial + T(2) * in[6] * x * y + in[7] * (r2 + T(2) * x * x);
  const T yd = y * radial + in[6] * (r2 + T(2) * y * y) + T(2) * in[7] * x * y;
  uv[0] = in[0] * xd + in[2];
  uv[1] = in[1] * yd + in[3];
}

// p = R(pose) X + t(pose), with the pose as angle-axis then translation.
template <typename T>
void Transform(const T* pose, const T* X, T* p) {
  ceres::AngleAxisRotatePoint(pose, X, p);
  for (int k = 0; k < 3; ++k) p[k] += pose[3 + k];
}

// w (uv - observed), the weighted residual of a projected corner.
template <typename T>
void Residual(const T* uv, const double* observed, double w, T* res) {
  res[0] = T(w) * (uv[0] - T(observed[0]));
  res[1] = T(w) * (uv[1] - T(observed[1]));
}

// A corner seen by the first camera: board point through the view's pose.
struct FirstCameraCorner {
  FirstCameraCorner(const cv::Point3f& X, const cv::Point2f& uv, double w) : X_{X.x, X.y, X.z}, uv_{uv.x, uv.y}, w_(w) {}
  template <typename T>
  bool operator()(const T* intr, const T* pose, T* res) const {
    const T X[3] = {T(X_[0]), T(X_[1]), T(X_[2])};
    T p[3], uv[2];
    Transform(pose, X, p);
    Project(intr, p, uv);
    Residual(uv, uv_, w_, res);
    return true;
  }
  double X_[3], uv_[2], w_;
};

// A corner seen by the second camera: through the view's pose, then the extrinsics.
struct SecondCameraCorner {
  SecondCameraCorner(const cv::Point3f& X, const cv::Point2f& uv, double w) : X_{X.x, X.y, X.z}, uv_{uv.x, uv.y}, w_(w) {}
  template <typename T>
  bool operator()(const T* intr, const T* pose, const T* extr, T* res) const {
    const T X[3] = {T(X_[0]), T(X_[1]), T(X_[2])};
    T p1[3], p2[3], uv[2];
    Transform(pose, X, p1);
    Transform(extr, p1, p2);
    Project(intr, p2, uv);
    Residual(uv, uv_, w_, res);
    return true;
  }
  double X_[3], uv_[2], w_;
};

std::array<double, 9> Intrinsics(const cv::Mat& K, const cv::Mat& D) {
  std::array<double, 9> in{K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), 0, 0, 0, 0, 0};
  // OpenCV's order k1 k2 p1 p2 k3 (further coefficients are not refined: they stay 0 here).
  for (int i = 0; i < 5 && i < static_cast<int>(D.total()); ++i) in[4 + i] = D.at<double>(i);
  return in;
}

// Pooled RMS over both cameras of the current parameters (plain residuals, no loss).
double PooledRms(ceres::Problem& problem) {
  double cost = 0;
  ceres::Problem::EvaluateOptions eo;
  std::vector<double> res;
  problem.Evaluate(eo, &cost, &res, nullptr, nullptr);
  double s = 0;
  for (double r : res) s += r * r;
  return res.empty() ? 0 : std::sqrt(s / (res.size() / 2.0));
}

}  // namespace

Result<JointRefineResult> RefineStereoJoint(const std::vector<std::vector<cv::Point3f>>& objects,
                                            const std::vector<std::vector<cv::Point2f>>& p1,
                                            const std::vector<std::vector<cv::Point2f>>& p2, const cv::Mat& K1,
                                            const cv::Mat& D1, const cv::Mat& K2, const cv::Mat& D2, const cv::Mat& R,
                                            const cv::Mat& T, const std::vector<cv::Vec3d>& rvecs1,
                                            const std::vector<cv::Vec3d>& tvecs1, const JointRefineOptions& opt) {
  const size_t n = objects.size();
  if (n == 0 || p1.size() != n || p2.size() != n || rvecs1.size() != n || tvecs1.size() != n)
    return Status::InvalidArgument("joint refinement: the views, their corners and poses do not match in number");
  std::array<double, 9> in1 = Intrinsics(K1, D1), in2 = Intrinsics(K2, D2);
  std::vector<std::array<double, 6>> poses(n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) poses[i][k] = rvecs1[i][k], poses[i][3 + k] = tvecs1[i][k];
  std::array<double, 6> extr{};
  {
    cv::Mat rv;
    cv::Rodrigues(R, rv);
    for (int k = 0; k < 3; ++k) extr[k] = rv.at<double>(k), extr[3 + k] = T.at<double>(k);
  }
  for (size_t i = 0; i < n; ++i)
    if (objects[i].size() != p1[i].size() || objects[i].size() != p2[i].size())
      return Status::InvalidArgument("joint refinement: view " + std::to_string(i) + " has unequal corner counts");
  // Held coefficients, as the calibration's own flags (k3 at index 8, p1 p2 at 6 and 7).
  std::vector<int> held;
  if (opt.fix_k3) held.push_back(8);
  if (opt.zero_tangential) held.insert(held.end(), {6, 7});
  std::unique_ptr<ceres::SubsetManifold> subset;
  if (!held.empty()) subset = std::make_unique<ceres::SubsetManifold>(9, held);
  // Every problem shares the parameters: the plain one (unit weights, no loss: the
  // errors), the fits (Huber, weighted) and the weighted one of the covariance.
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  const size_t residuals = [&] {
    size_t r = 0;
    for (const auto& o : objects) r += 4 * o.size();
    return r;
  }();
  // w1[i], w2[i]: the weights of view i's corners in each camera.
  const auto build = [&](ceres::Problem* pr, bool huber, const std::vector<double>& w1, const std::vector<double>& w2) {
    for (size_t i = 0; i < n; ++i)
      for (size_t k = 0; k < objects[i].size(); ++k) {
        pr->AddResidualBlock(new ceres::AutoDiffCostFunction<FirstCameraCorner, 2, 9, 6>(
                                 new FirstCameraCorner(objects[i][k], p1[i][k], w1[i])),
                             huber ? new ceres::HuberLoss(opt.huber_px) : nullptr, in1.data(), poses[i].data());
        pr->AddResidualBlock(new ceres::AutoDiffCostFunction<SecondCameraCorner, 2, 9, 6, 6>(
                                 new SecondCameraCorner(objects[i][k], p2[i][k], w2[i])),
                             huber ? new ceres::HuberLoss(opt.huber_px) : nullptr, in2.data(), poses[i].data(),
                             extr.data());
      }
    if (subset) {
      pr->SetManifold(in1.data(), subset.get());
      pr->SetManifold(in2.data(), subset.get());
    }
  };
  const std::vector<double> ones(n, 1.0);
  std::vector<double> w1(n, opt.first_weight), w2(n, opt.second_weight);
  ceres::Problem plain(po), fit(po);
  build(&plain, false, ones, ones);
  build(&fit, true, w1, w2);
  JointRefineResult out;
  out.start_rms_px = PooledRms(plain);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_SCHUR;
  so.max_num_iterations = opt.max_iterations;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  const auto finite = [](const double* v, size_t k) {
    for (size_t i = 0; i < k; ++i)
      if (!std::isfinite(v[i])) return false;
    return true;
  };
  const auto solve = [&](ceres::Problem* pr) -> Status {
    ceres::Solver::Summary summary;
    ceres::Solve(so, pr, &summary);
    if (!summary.IsSolutionUsable() || !finite(in1.data(), 9) || !finite(in2.data(), 9) || !finite(extr.data(), 6))
      return Status::InvalidArgument("the joint stereo refinement did not converge: " + summary.BriefReport());
    out.iterations += static_cast<int>(summary.iterations.size());
    return Status::Ok();
  };
  if (Status st = solve(&fit); !st.ok()) return st;
  if (opt.weight_views) {
    // Each view's weight in a camera: that camera's pooled RMS over the view's own
    // (inverse standard deviation, relative, so Huber's scale keeps its meaning in
    // pixels), then a second fit from the first's solution.
    std::vector<double> e1(n, 0.0), e2(n, 0.0);
    double s1 = 0, s2 = 0;
    size_t m = 0;
    for (size_t i = 0; i < n; ++i) {
      for (size_t k = 0; k < objects[i].size(); ++k) {
        double r[2];
        FirstCameraCorner(objects[i][k], p1[i][k], 1.0)(in1.data(), poses[i].data(), r);
        e1[i] += r[0] * r[0] + r[1] * r[1];
        SecondCameraCorner(objects[i][k], p2[i][k], 1.0)(in2.data(), poses[i].data(), extr.data(), r);
        e2[i] += r[0] * r[0] + r[1] * r[1];
      }
      s1 += e1[i], s2 += e2[i], m += objects[i].size();
      e1[i] = std::sqrt(e1[i] / std::max<size_t>(1, objects[i].size()));
      e2[i] = std::sqrt(e2[i] / std::max<size_t>(1, objects[i].size()));
    }
    const double pooled1 = std::sqrt(s1 / std::max<size_t>(1, m)), pooled2 = std::sqrt(s2 / std::max<size_t>(1, m));
    for (size_t i = 0; i < n; ++i) {
      w1[i] = opt.first_weight * pooled1 / std::max(e1[i], opt.view_rms_floor_px);
      w2[i] = opt.second_weight * pooled2 / std::max(e2[i], opt.view_rms_floor_px);
    }
    out.first_view_weights = w1;
    out.second_view_weights = w2;
    ceres::Problem refit(po);
    build(&refit, true, w1, w2);
    if (Status st = solve(&refit); !st.ok()) return st;
  }
  out.rms_px = PooledRms(plain);

  // Covariance of the least-squares problem with the fit's weights at the
  // solution, its variance factor from that problem's residuals.
  ceres::Problem weighted(po);
  build(&weighted, false, w1, w2);
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  ceres::Covariance cov(co);
  const std::vector<std::pair<const double*, const double*>> blocks = {
      {in1.data(), in1.data()}, {in2.data(), in2.data()}, {extr.data(), extr.data()}};
  const size_t free_params = 2 * (9 - held.size()) + 6 * n + 6;
  if (residuals > free_params && cov.Compute(blocks, &weighted)) {
    double ss = 0;
    {
      double cost = 0;
      weighted.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
      ss = 2 * cost;
    }
    const double sigma2 = ss / static_cast<double>(residuals - free_params);
    double c9[81], c6[36];
    const auto diag_sd = [&](const double* c, int k, int i) { return std::sqrt(std::max(0.0, c[i * k + i] * sigma2)); };
    if (cov.GetCovarianceBlock(in1.data(), in1.data(), c9))
      for (int i = 0; i < 9; ++i) out.first_std[i] = diag_sd(c9, 9, i);
    if (cov.GetCovarianceBlock(in2.data(), in2.data(), c9))
      for (int i = 0; i < 9; ++i) out.second_std[i] = diag_sd(c9, 9, i);
    if (cov.GetCovarianceBlock(extr.data(), extr.data(), c6)) {
      for (int i = 0; i < 3; ++i) out.rotation_std_deg[i] = diag_sd(c6, 6, i) * 180.0 / M_PI;
      for (int i = 0; i < 3; ++i) out.translation_std[i] = diag_sd(c6, 6, 3 + i);
      out.covariance_ok = true;
    }
  }

  const auto camera = [](const std::array<double, 9>& in, cv::Mat* K, cv::Mat* D) {
    *K = (cv::Mat_<double>(3, 3) << in[0], 0, in[2], 0, in[1], in[3], 0, 0, 1);
    *D = (cv::Mat_<double>(1, 5) << in[4], in[5], in[6], in[7], in[8]);
  };
  camera(in1, &out.K1, &out.D1);
  camera(in2, &out.K2, &out.D2);
  cv::Mat rv = (cv::Mat_<double>(3, 1) << extr[0], extr[1], extr[2]);
  cv::Rodrigues(rv, out.R);
  out.T = (cv::Mat_<double>(3, 1) << extr[3], extr[4], extr[5]);
  for (const auto& p : poses) {
    out.rvecs.emplace_back(p[0], p[1], p[2]);
    out.tvecs.emplace_back(p[3], p[4], p[5]);
  }
  return out;
}

}  // namespace saccade::calib
