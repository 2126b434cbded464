#include "tests/support/motion_generators.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "engine/core/event_span.h"

namespace saccade::test {

void InverseWarp(const motion::WarpModel& m, const double* th, double qx, double qy, double dt, double* px,
                 double* py) {
  using motion::WarpKind;
  switch (m.kind) {
    case WarpKind::kTranslation:
      *px = qx - th[0] * dt;
      *py = qy - th[1] * dt;
      return;
    case WarpKind::kRotation: {
      const double c = std::cos(-th[0] * dt), s = std::sin(-th[0] * dt);
      *px = c * qx - s * qy;
      *py = s * qx + c * qy;
      return;
    }
    case WarpKind::kAffine:
    case WarpKind::kSimilarity: {
      Eigen::Matrix2d M;
      Eigen::Vector2d b;
      if (m.kind == WarpKind::kAffine) {
        M << th[0], th[1], th[2], th[3];
        b << th[4], th[5];
      } else {
        M << th[3], -th[2], th[2], th[3];
        b << th[0], th[1];
      }
      const Eigen::Vector2d p = (Eigen::Matrix2d::Identity() + M * dt).inverse() * (Eigen::Vector2d(qx, qy) - b * dt);
      *px = p.x();
      *py = p.y();
      return;
    }
    case WarpKind::kTimeVariantAffine:
      *px = (qx + th[0] * dt) / (1 + th[2] * dt);
      *py = (qy + th[1] * dt) / (1 + th[2] * dt);
      return;
    case WarpKind::kScaling:
      *px = m.cx + (qx - m.cx) / (1 + th[0] * dt);
      *py = m.cy + (qy - m.cy) / (1 + th[0] * dt);
      return;
  }
}

motion::WindowEvents SpotWindow(const motion::WarpModel& m, const double* theta, const motion::PixelFrame& frame,
                                const motion::PixelRoi& roi, size_t count, int spots, double span_s, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<std::pair<double, double>> q(static_cast<size_t>(spots));
  const int margin = std::min(roi.width(), roi.height()) / 5;
  for (auto& s : q) {
    const double u = roi.x0 + margin + U(rng) * (roi.width() - 2 * margin);
    const double v = roi.y0 + margin + U(rng) * (roi.height() - 2 * margin);
    s = {(u - frame.cx) / frame.fx, (v - frame.cy) / frame.fy};
  }
  motion::WindowEvents w;
  w.frame = frame;
  w.t_ref_us = 0;
  w.span_s = span_s;
  w.image_width = roi.x1;
  w.image_height = roi.y1;
  w.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const auto& s = q[static_cast<size_t>(rng() % static_cast<unsigned>(spots))];
    const double dt = (U(rng) - 0.5) * span_s;
    double px, py;
    InverseWarp(m, theta, s.first, s.second, dt, &px, &py);
    w.push(Eigen::Vector2f(static_cast<float>(px), static_cast<float>(py)), static_cast<float>(dt),
           (i & 1) ? int8_t{1} : int8_t{-1});
  }
  return w;
}

std::vector<Event> LoomingEvents(const LoomingScene& sc) {
  std::mt19937 rng(sc.seed);
  std::uniform_real_distribution<double> U(0, 1);
  const motion::PixelFrame& f = sc.frame;
  const motion::PixelRoi& roi = sc.roi;
  // Rings in the reference image, placed without overlap.
  struct Ring { double cx, cy, r; };
  std::vector<Ring> rings;
  for (int tries = 0; tries < 4000 && static_cast<int>(rings.size()) < sc.rings; ++tries) {
    const double r = 12 + U(rng) * 28;
    const double cx = roi.x0 + r + 12 + U(rng) * (roi.width() - 2 * r - 24);
    const double cy = roi.y0 + r + 12 + U(rng) * (roi.height() - 2 * r - 24);
    bool ok = cx - r > roi.x0 + 10 && cy - r > roi.y0 + 10 && cx + r < roi.x1 - 10 && cy + r < roi.y1 - 10;
    for (const auto& o : rings)
      if (std::hypot(o.cx - cx, o.cy - cy) < o.r + r + 14) ok = false;
    if (ok) rings.push_back({cx, cy, r});
  }
  const double a[3] = {sc.a_x, sc.a_y, sc.a_z};
  motion::WarpModel tv{motion::WarpKind::kTimeVariantAffine};
  std::vector<Event> out;
  // Each ring point q at t_ref traces p(t); sample times finely enough that the
  // point moves ~0.25 px per step and emit one event per pixel it enters.
  for (const auto& ring : rings) {
    const int n_angles = static_cast<int>(2 * M_PI * ring.r * 2);
    for (int k = 0; k < n_angles; ++k) {
      const double ang = (k + U(rng)) * 2 * M_PI / n_angles;
      const double qu = ring.cx + ring.r * std::cos(ang), qv = ring.cy + ring.r * std::sin(ang);
      const double qx = (qu - f.cx) / f.fx, qy = (qv - f.cy) / f.fy;
      const int steps = 400;
      int last_u = INT32_MIN, last_v = INT32_MIN;
      for (int s = 0; s <= steps; ++s) {
        const double t = -0.5 * sc.span_s + sc.span_s * (s + U(rng) * 0.5) / steps;  // t - t_ref
        double px, py;
        InverseWarp(tv, a, qx, qy, -t, &px, &py);
        const int u = static_cast<int>(std::lround(f.fx * px + f.cx)), v = static_cast<int>(std::lround(f.fy * py + f.cy));
        if (u == last_u && v == last_v) continue;
        last_u = u; last_v = v;
        if (u < 0 || v < 0 || u > 65535 || v > 65535) continue;
        const int64_t t_us = sc.t_ref_us + static_cast<int64_t>(std::llround(t * 1e6));
        // Growing ring: its outside turns darker (OFF) when the dark disc expands over it.
        for (int r = 0; r < sc.repeats; ++r)
          out.emplace_back(t_us + 7 * r, static_cast<uint16_t>(u), static_cast<uint16_t>(v), int8_t{0});
      }
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Event& x, const Event& y) { return x.t_us < y.t_us; });
  return out;
}

motion::WindowEvents LoomingWindow(const LoomingScene& sc) {
  const std::vector<Event> events = LoomingEvents(sc);
  const motion::Undistorter und(320, 240, sc.frame);
  return motion::MakeWindow(EventSpan(events.data(), events.size()), und, sc.t_ref_us);
}

}  // namespace saccade::test
