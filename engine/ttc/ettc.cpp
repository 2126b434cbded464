#include "engine/ttc/ettc.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>

namespace saccade::ttc {

namespace {

double Median(std::vector<double>* v) {
  if (v->empty()) return 0;
  const auto mid = v->begin() + static_cast<ptrdiff_t>(v->size() / 2);
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}

// The 3x3 Sobel / 8 at an inner pixel of a float image, as cv::Sobel computes it to the
// bit (its separable passes in float, the scale on the smoothing kernel; the powers of
// two make the products exact, so fused or not the result is the same). Only pixels with
// events need the derivatives, a few per cent of a whole-sensor surface, so no
// derivative image is made.
float SobelX(const cv::Mat& img, int u, int v) {
  const float *r0 = img.ptr<float>(v - 1), *r1 = img.ptr<float>(v), *r2 = img.ptr<float>(v + 1);
  const float d0 = r0[u + 1] - r0[u - 1], d1 = r1[u + 1] - r1[u - 1], d2 = r2[u + 1] - r2[u - 1];
  return (d0 + d2) * 0.125f + d1 * 0.25f;
}
float SobelY(const cv::Mat& img, int u, int v) {
  const float *r0 = img.ptr<float>(v - 1), *r2 = img.ptr<float>(v + 1);
  const float s0 = (r0[u - 1] + r0[u + 1]) * 0.125f + r0[u] * 0.25f;
  const float s2 = (r2[u - 1] + r2[u + 1]) * 0.125f + r2[u] * 0.25f;
  return s2 - s0;
}

struct Gradient {
  float x, y;
};
Gradient GradientAt(const cv::Mat& S, int u, int v) { return {SobelX(S, u, v), SobelY(S, u, v)}; }

// (d2S/dx2, d2S/dy2, d2S/dxdy) at a pixel two or more from the border: the same Sobel
// of the first derivatives around it (of gx in x and y, of gy in y).
Eigen::Vector3d SecondDerivatives(const cv::Mat& S, int u, int v) {
  float gx[3][3], gy[3][3];  // [dy + 1][dx + 1]
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      gx[dy + 1][dx + 1] = SobelX(S, u + dx, v + dy);
      gy[dy + 1][dx + 1] = SobelY(S, u + dx, v + dy);
    }
  const auto sobel_x = [](const float g[3][3]) {
    const float d0 = g[0][2] - g[0][0], d1 = g[1][2] - g[1][0], d2 = g[2][2] - g[2][0];
    return (d0 + d2) * 0.125f + d1 * 0.25f;
  };
  const auto sobel_y = [](const float g[3][3]) {
    const float s0 = (g[0][0] + g[0][2]) * 0.125f + g[0][1] * 0.25f;
    const float s2 = (g[2][0] + g[2][2]) * 0.125f + g[2][1] * 0.25f;
    return s2 - s0;
  };
  return {sobel_x(gx), sobel_y(gy), sobel_y(gx)};
}

}  // namespace

LinearSolve SolveLinear(const std::vector<FlowRow>& rows, int irls_iterations, int min_rows) {
  LinearSolve out;
  out.rows = static_cast<int>(rows.size());
  if (out.rows < std::max(3, min_rows)) return out;
  // Geometric rows g . a = h.
  std::vector<Eigen::Vector3d> g(rows.size());
  std::vector<double> h(rows.size());
  std::vector<double> mag(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const FlowRow& r = rows[k];
    const double n2 = r.nx * r.nx + r.ny * r.ny, n = std::sqrt(n2);
    g[k] = Eigen::Vector3d(r.nx, r.ny, r.dt * n2 - (r.x * r.nx + r.y * r.ny)) / n;
    h[k] = -n;
    mag[k] = n;
  }
  const double floor_scale = 1e-9 * std::max(1e-12, Median(&mag));
  std::vector<double> w(rows.size(), 1.0), res(rows.size());
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double scale = 0;
  for (int it = 0; it <= irls_iterations; ++it) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < rows.size(); ++k) {
      M.noalias() += w[k] * g[k] * g[k].transpose();
      b.noalias() += w[k] * h[k] * g[k];
    }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(M);
    if (ldlt.info() != Eigen::Success) return out;
    a = ldlt.solve(b);
    if (!a.allFinite()) return out;
    std::vector<double> absr(rows.size());
    for (size_t k = 0; k < rows.size(); ++k) {
      res[k] = g[k].dot(a) - h[k];
      absr[k] = std::fabs(res[k]);
    }
    scale = std::max(floor_scale, 1.4826 * Median(&absr));
    const double c = 2.385 * scale;  // Cauchy constant for 95 % efficiency
    for (size_t k = 0; k < rows.size(); ++k) w[k] = 1.0 / (1.0 + (res[k] / c) * (res[k] / c));
  }
  out.a = a;
  out.scale = scale;
  for (size_t k = 0; k < rows.size(); ++k)
    if (std::fabs(res[k]) < 3 * scale) ++out.inliers;
  out.ok = out.inliers >= 0.4 * out.rows;
  return out;
}

double RegistrationCost(const repr::LinearTimeSurface& lts, const motion::PixelFrame& frame,
                        const std::vector<ContourPoint>& points, const Eigen::Vector3d& a, double scale_s,
                        Eigen::Vector3d* gradient, Eigen::Matrix3d* gauss_newton) {
  const cv::Mat& S = lts.surface();
  const int w = S.cols, h = S.rows;
  const double c = scale_s * scale_s;
  const double ox = frame.cx - lts.roi.x0, oy = frame.cy - lts.roi.y0;
  double outside = 0;
  for (const auto& p : points) outside = std::max(outside, -p.dt);
  double cost = 0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const double wx = p.x + (a.z() * p.x - a.x()) * p.dt, wy = p.y + (a.z() * p.y - a.y()) * p.dt;
    const double px = frame.fx * wx + ox, py = frame.fy * wy + oy;
    double r = outside, drx = 0, dry = 0;
    if (px >= 1 && py >= 1 && px < w - 2 && py < h - 2) {
      const int ix = static_cast<int>(px), iy = static_cast<int>(py);
      const double fx = px - ix, fy = py - iy;
      const float* r0 = S.ptr<float>(iy) + ix;
      const float* r1 = S.ptr<float>(iy + 1) + ix;
      const double s00 = r0[0], s10 = r0[1], s01 = r1[0], s11 = r1[1];
      r = (1 - fy) * ((1 - fx) * s00 + fx * s10) + fy * ((1 - fx) * s01 + fx * s11);
      drx = (1 - fy) * (s10 - s00) + fy * (s11 - s01);
      dry = (1 - fx) * (s01 - s00) + fx * (s11 - s10);
    }
    const double s = r * r;
    cost += c * s / (c + s);
    if (!gradient && !gauss_newton) continue;
    const double rho1 = c * c / ((c + s) * (c + s));
    const Eigen::Vector3d J(-drx * frame.fx * p.dt, -dry * frame.fy * p.dt,
                            (drx * frame.fx * p.x + dry * frame.fy * p.y) * p.dt);
    g.noalias() += 2 * rho1 * r * J;
    H.noalias() += 2 * rho1 * J * J.transpose();
  }
  if (gradient) *gradient = g;
  if (gauss_newton) *gauss_newton = H;
  return cost;
}

Registration Register(const repr::LinearTimeSurface& lts, const motion::PixelFrame& frame,
                      const std::vector<ContourPoint>& points, const Eigen::Vector3d& a0,
                      const RegistrationOptions& opt) {
  Registration out;
  out.a = a0;
  Eigen::Vector3d g;
  Eigen::Matrix3d H;
  double cost = RegistrationCost(lts, frame, points, out.a, opt.scale_s, &g, &H);
  out.start_cost = cost;
  double lambda = 1e-3;
  for (int it = 0; it < opt.max_iterations; ++it) {
    ++out.iterations;
    bool stepped = false;
    for (int tries = 0; tries < 8 && !stepped; ++tries) {
      Eigen::Matrix3d A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-30);
      const Eigen::Vector3d d = A.ldlt().solve(-g);
      if (!d.allFinite()) break;
      const Eigen::Vector3d trial = out.a + d;
      Eigen::Vector3d g2;
      Eigen::Matrix3d H2;
      const double c2 = RegistrationCost(lts, frame, points, trial, opt.scale_s, &g2, &H2);
      if (c2 < cost) {
        const bool tiny = d.norm() < 1e-10 * (1 + out.a.norm()) || (cost - c2) < 1e-12 * cost;
        out.a = trial; cost = c2; g = g2; H = H2;
        lambda = std::max(1e-9, lambda / 3);
        stepped = true;
        if (tiny) it = opt.max_iterations;
      } else {
        lambda *= 4;
      }
    }
    if (!stepped) break;
  }
  out.cost = cost;
  out.ok = out.a.allFinite() && cost <= out.start_cost;
  return out;
}

EttcEstimate EstimateEttc(const motion::WindowEvents& ev, const motion::PixelRoi& roi, const EttcOptions& opt) {
  EttcEstimate out;
  if (roi.empty() || ev.size() == 0) {
    out.reason = "no events in the region";
    return out;
  }
  // Plane fits bucket the window's events by pixel, in the pass that builds the
  // LTS; the LTS-gradient variant needs no bucketing. The surface, the index and the
  // gradient images cover the whole region and are kept per thread from one window to
  // the next: fresh ones cost more in page faults than the estimate itself (a
  // whole-sensor batch, with ContrastFunction's buffer pool: 124 against 22 ms).
  thread_local repr::LinearTimeSurface lts;
  thread_local std::optional<motion::PixelEventIndex> bucketed;
  const bool fits = opt.flow_source != FlowSource::kLtsGradient;
  if (fits) repr::BuildLinearTimeSurfaceInto(ev, roi, opt.lts, &lts, &bucketed);
  else lts = repr::BuildLinearTimeSurface(ev, roi, opt.lts);
  const motion::PixelEventIndex* index = fits ? &*bucketed : nullptr;
  const cv::Mat& S = lts.surface();
  bool consensus = opt.flow_source == FlowSource::kConsensus;
  if (index) {
    out.recrossed = index->RecrossedShare(ev.span_s);
    consensus = consensus || (opt.flow_source == FlowSource::kPlaneFit && out.recrossed > opt.recrossed_share);
  }
  out.normal_flow = !index ? "lts" : consensus ? "consensus" : "band";
  motion::NormalFlowOptions wide = opt.flow;
  wide.radius_px = std::min(16, opt.flow.radius_px + 1);  // the consensus tolerates other edges in a wider window

  // Contour band: steep enough, smooth enough, an event there, away from the sentinel.
  std::vector<std::pair<int, int>> quadrant[4];
  const int margin = (consensus ? wide : opt.flow).radius_px + 1;
  const double sentinel = lts.empty_value;
  for (int v = margin; v < S.rows - margin; ++v) {
    const float* s = S.ptr<float>(v);
    const int* cnt = lts.count.ptr<int>(v);
    for (int u = margin; u < S.cols - margin; ++u) {
      if (cnt[u] == 0 || std::fabs(s[u] - sentinel) < 0.1 * sentinel) continue;
      const Gradient g = GradientAt(S, u, v);
      const double g2 = static_cast<double>(g.x) * g.x + static_cast<double>(g.y) * g.y;
      if (g2 <= opt.min_gradient_sq) continue;
      const Eigen::Vector3d d2 = SecondDerivatives(S, u, v);
      if (d2.x() * d2.x() + d2.y() * d2.y() + 2.0 * d2.z() * d2.z() >= opt.max_second_derivative) continue;
      if (g.x == 0 || g.y == 0) continue;
      const int q = (g.x > 0 ? 0 : 1) + (g.y > 0 ? 0 : 2);
      quadrant[q].emplace_back(u, v);
    }
  }
  std::mt19937 rng(opt.seed);
  std::vector<std::pair<int, int>> picked;
  for (auto& q : quadrant) {
    // A random n of the quadrant's pixels: the first n steps of a Fisher-Yates shuffle.
    const size_t n = std::min(q.size(), static_cast<size_t>(opt.points_per_quadrant));
    for (size_t i = 0; i < n; ++i) {
      const size_t j = i + static_cast<size_t>(rng() % (q.size() - i));
      std::swap(q[i], q[j]);
    }
    picked.insert(picked.end(), q.begin(), q.begin() + static_cast<ptrdiff_t>(n));
  }
  out.points = static_cast<int>(picked.size());
  if (out.points < opt.min_points) {
    out.reason = std::to_string(out.points) + " contour points on the time surface; at least " +
                 std::to_string(opt.min_points) + " needed";
    return out;
  }

  const motion::PixelFrame& fr = ev.frame;
  std::vector<FlowRow> rows;
  rows.reserve(picked.size());
  std::vector<double> displacement;  // px over the window
  displacement.reserve(picked.size());
  out.contour.reserve(picked.size());
  for (const auto& [u, v] : picked) {
    const double x = (u + roi.x0 - fr.cx) / fr.fx, y = (v + roi.y0 - fr.cy) / fr.fy;
    const double t_s = S.at<float>(v, u);
    // The local plane t = a dx + b dy + t_point (s, px).
    const Gradient g = GradientAt(S, u, v);
    double a = g.x, b = g.y, t_point = t_s;
    if (index) {
      const auto f = consensus
                         ? motion::FitNormalFlowConsensus(*index, u, v, t_s, ev.span_s, wide, opt.consensus)
                         : motion::FitNormalFlow(*index, u, v, t_s, std::hypot(a, b), opt.flow);
      if (!f) continue;
      // The plane's time at the point, not the LTS value: the nearest-in-time rule
      // pulls LTS values towards t_ref by a fraction of a pixel's crossing time,
      // which biases the registration towards faster expansion; the plane fit
      // averages that out.
      a = f->a;
      b = f->b;
      t_point = f->t;
    }
    out.contour.push_back({x, y, -t_point});
    if (const double g = std::hypot(a, b); g > 0) displacement.push_back(ev.span_s / g);
    const double ga = a * fr.fx, gb = b * fr.fy;  // time gradient in normalised coordinates
    const double g2 = ga * ga + gb * gb;
    rows.push_back({x, y, -t_point, ga / g2, gb / g2});
  }
  out.flows = static_cast<int>(rows.size());
  if (!displacement.empty()) out.flow_px = Median(&displacement);
  out.linear = SolveLinear(rows, opt.linear_iterations, opt.min_points);
  out.linear_ok = out.linear.ok;
  out.a_linear = out.linear.a;
  out.a = out.linear.a;
  out.ok = out.linear_ok;
  if (!out.linear_ok) {
    if (out.flows < std::max(3, opt.min_points))
      out.reason = std::to_string(out.flows) + " of " + std::to_string(out.points) +
                   " contour points had a normal flow; at least " + std::to_string(std::max(3, opt.min_points)) +
                   " needed";
    else if (out.linear.scale > 0)
      out.reason = "linear solve: " + std::to_string(out.linear.inliers) + " of " + std::to_string(out.linear.rows) +
                   " normal flows agree with the fit; at least 40 % needed";
    else
      out.reason = "linear solve: the normal flows do not determine the motion (singular system)";
    return out;
  }
  if (!opt.refine) return out;
  RegistrationOptions ro = opt.registration;
  if (ro.scale_s <= 0) ro.scale_s = std::max(1e-3, ro.scale_fraction * ev.span_s);
  out.registration = Register(lts, fr, out.contour, out.a_linear, ro);
  if (out.registration.ok) out.a = out.registration.a;
  return out;
}

}  // namespace saccade::ttc
