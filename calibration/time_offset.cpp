#include "calibration/time_offset.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <opencv2/imgproc.hpp>

namespace saccade::calib {

namespace {

double Wrap(double x, double p) {
  const double r = std::fmod(x, p);
  return r < 0 ? r + p : r;
}

// The circular mean phase (us) of the events of one polarity inside the still intervals.
double BurstPhase(const EventSpan& events, const std::vector<PosePair>& poses, int polarity, int64_t period) {
  std::complex<double> sum(0, 0);
  for (const auto& p : poses)
    for (const Event& e : events.slice(p.still.t0_us, p.still.t1_us))
      if (e.polarity == polarity) sum += std::polar(1.0, 2 * M_PI * Wrap(static_cast<double>(e.t_us), period) / period);
  return Wrap(std::arg(sum) / (2 * M_PI) * period, period);
}

struct SquareSamples {
  std::vector<cv::Point> centre;
  std::vector<int> parity;
  int radius = 1;
};

// Centres of the squares between inner corners, and their checkerboard parity.
SquareSamples Squares(const std::vector<cv::Point2f>& c, const CheckerboardOptions& board, double scale) {
  SquareSamples s;
  double spacing = 1e9;
  for (int r = 0; r + 1 < board.inner_rows; ++r)
    for (int k = 0; k + 1 < board.inner_cols; ++k) {
      const auto at = [&](int rr, int kk) { return c[static_cast<size_t>(rr * board.inner_cols + kk)]; };
      const cv::Point2f m = (at(r, k) + at(r, k + 1) + at(r + 1, k) + at(r + 1, k + 1)) * 0.25f;
      s.centre.emplace_back(static_cast<int>(std::lround(m.x * scale)), static_cast<int>(std::lround(m.y * scale)));
      s.parity.push_back((r + k) % 2);
      spacing = std::min(spacing, static_cast<double>(cv::norm(at(r, k + 1) - at(r, k))));
    }
  s.radius = std::max(1, static_cast<int>(spacing * scale / 5));
  return s;
}

// Mean grey of the two parities' squares: {parity 0, parity 1}.
std::pair<double, double> ParityMeans(const cv::Mat& grey, const SquareSamples& s) {
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  for (size_t i = 0; i < s.centre.size(); ++i) {
    cv::Rect r(s.centre[i].x - s.radius, s.centre[i].y - s.radius, 2 * s.radius + 1, 2 * s.radius + 1);
    r &= cv::Rect(0, 0, grey.cols, grey.rows);
    if (r.area() == 0) continue;
    sum[s.parity[i]] += cv::mean(grey(r))[0];
    ++n[s.parity[i]];
  }
  return {n[0] ? sum[0] / n[0] : 0.0, n[1] ? sum[1] / n[1] : 0.0};
}

// The span around `centre` where a departure signal stays below a fifth of the way
// from its still level (its lowest tenth) to its largest, the crossings
// interpolated linearly; false if the signal does not leave and return within the samples.
bool StillSpan(const std::vector<double>& t, const std::vector<double>& d, double centre, double* t0, double* t1) {
  if (t.size() < 5) return false;
  std::vector<double> s = d;
  std::sort(s.begin(), s.end());
  const double floor = s[s.size() / 10], top = s.back();
  if (top <= floor) return false;
  const double th = floor + 0.2 * (top - floor);
  size_t c = 0;
  for (size_t i = 1; i < t.size(); ++i)
    if (std::fabs(t[i] - centre) < std::fabs(t[c] - centre)) c = i;
  if (d[c] >= th) return false;
  size_t a = c, b = c;
  while (a > 0 && d[a - 1] < th) --a;
  while (b + 1 < t.size() && d[b + 1] < th) ++b;
  if (a == 0 || b + 1 == t.size()) return false;
  const auto cross = [&](size_t lo, size_t hi) {
    const double w = (th - d[lo]) / (d[hi] - d[lo]);
    return t[lo] + w * (t[hi] - t[lo]);
  };
  *t0 = cross(a, a - 1);
  *t1 = cross(b, b + 1);
  return true;
}

}  // namespace

double BoardShare(double phase, double on, double off, double period, double exposure, double ramp) {
  if (off <= on) off += period;
  const double L = off - on;
  const double r = std::clamp(ramp, 0.0, std::min(L, period - L));
  // The integral of the board's visibility from `on` to on + y (y in [0, P)): a
  // linear rise over r from `on`, full until `off`, a linear fall over r.
  const auto within = [&](double y) {
    if (r > 0 && y < r) return y * y / (2 * r);
    if (y < L) return y - r / 2;
    if (r > 0 && y < L + r) return L - r / 2 + (y - L) - (y - L) * (y - L) / (2 * r);
    return L;
  };
  const auto G = [&](double x) {
    const double k = std::floor((x - on) / period);
    return k * L + within(x - on - k * period);
  };
  if (exposure <= 0) return 0.0;
  return std::clamp((G(phase + exposure / 2) - G(phase - exposure / 2)) / exposure, 0.0, 1.0);
}

Result<TimeOffsetEstimate> EstimateRgbTimeOffset(const EventSpan& events, const std::vector<BlinkFrame>& blink,
                                                 const std::vector<PosePair>& all_poses, io::FrameSource* frames,
                                                 const CheckerboardOptions& board, int64_t period,
                                                 const TimeOffsetOptions& opt, const Progress& progress) {
  if (!frames || frames->size() < 3) return Status::InvalidArgument("the time offset needs RGB frames");
  if (opt.exposure_us <= 0)
    return Status::InvalidArgument("the time offset needs the RGB exposure (--rgb-exposure-us, or the session's board)");
  if (opt.exposure_us >= period)
    return Status::InvalidArgument("an RGB exposure of " + std::to_string(opt.exposure_us) + " us spans the whole " +
                                   std::to_string(period) + " us flash period: no frame can tell the blink's phase");
  std::vector<PosePair> poses;
  for (const auto& p : all_poses)
    if (p.rgb.found) poses.push_back(p);
  if (poses.size() < 2) return Status::InvalidArgument("the time offset needs at least two poses with the board in RGB");
  const auto& ts = frames->timestamps();
  // RGB frames read once, small and grey.
  const double scale = std::min(1.0, 360.0 / std::max(1, frames->width()));
  // Linear light: an 8-bit frame holds luminance^(1 / gamma), and the share of an
  // exposure on the board is linear in luminance, not in the encoded value.
  cv::Mat lut(1, 256, CV_32F);
  for (int i = 0; i < 256; ++i) lut.at<float>(i) = static_cast<float>(std::pow(i / 255.0, opt.gamma));
  std::vector<cv::Mat> small(ts.size());
  for (size_t j = 0; j < ts.size(); ++j) {
    if (!progress.report(0.8 * static_cast<double>(j) / ts.size(), "reading RGB frames")) return Status::Cancelled("cancelled");
    auto f = frames->read(j);
    if (!f.ok()) return Status::InvalidArgument("RGB frame " + std::to_string(j) + ": " + f.status().message());
    cv::Mat lin;
    cv::LUT(io::Grey8(*f), lut, lin);
    cv::resize(lin, small[j], cv::Size(), scale, scale, cv::INTER_AREA);
  }
  TimeOffsetEstimate est;
  est.period_us = period;

  // Coarse: each pose's still interval seen by both cameras. The events' masks
  // and the RGB frames' background (outside the board) depart from the pose's own
  // as the rig eases out of it and return as it eases in; each camera's interval
  // is where its departure stays below a fifth of the way from its still level to
  // its largest, crossing times interpolated between samples. The easing is
  // symmetric, so the intervals' centres agree whatever the two measures' scales.
  // A flash period's mask shows the board at its two switches inside the period,
  // which need not straddle the period's middle: its time is its events' mean.
  std::vector<double> blink_t(blink.size());
  for (size_t k = 0; k < blink.size(); ++k) {
    double sum = 0;
    size_t n = 0;
    for (const Event& e : events.slice(blink[k].t0_us, blink[k].t1_us)) sum += static_cast<double>(e.t_us - blink[k].t0_us), ++n;
    blink_t[k] = static_cast<double>(blink[k].t0_us) + (n ? sum / static_cast<double>(n) : 0.5 * (blink[k].t1_us - blink[k].t0_us));
  }
  std::vector<double> centre_shifts;
  for (const auto& p : poses) {
    const double centre = 0.5 * (p.still.t0_us + p.still.t1_us);
    const double reach = static_cast<double>(opt.search_us) + 0.5 * (p.still.t1_us - p.still.t0_us) + 400000;
    // Events: 1 - IoU of each flash period's mask with the pose's majority mask.
    cv::Mat votes;
    int n_still = 0;
    for (const auto& b : blink)
      if (b.t0_us >= p.still.t0_us && b.t1_us <= p.still.t1_us && b.usable) {
        if (votes.empty()) votes = cv::Mat::zeros(b.mask.size(), CV_32F);
        cv::accumulate(b.mask, votes);
        ++n_still;
      }
    if (n_still < 2) continue;
    const cv::Mat majority = votes > 127.5 * n_still;
    std::vector<double> et, ed;
    for (size_t k = 0; k < blink.size(); ++k) {
      const BlinkFrame& b = blink[k];
      const double t = blink_t[k];
      if (std::fabs(t - centre) > reach) continue;
      cv::Mat i, u;
      cv::bitwise_and(majority, b.mask, i);
      cv::bitwise_or(majority, b.mask, u);
      const int nu = cv::countNonZero(u);
      et.push_back(t);
      ed.push_back(nu > 0 ? 1.0 - static_cast<double>(cv::countNonZero(i)) / nu : 1.0);
    }
    // RGB: mean change from the pose's sharp frame outside its board.
    const cv::Mat& ref = small[static_cast<size_t>(p.rgb_frame)];
    cv::Mat mask(ref.size(), CV_8U, cv::Scalar(255));
    {
      std::vector<cv::Point2f> hull;
      cv::convexHull(p.rgb.corners, hull);
      cv::Point2f c(0, 0);
      for (const auto& q : hull) c += q;
      c *= 1.f / static_cast<float>(hull.size());
      std::vector<cv::Point> poly;
      for (const auto& q : hull) poly.emplace_back(cv::Point2f((c + (q - c) * 1.6f) * static_cast<float>(scale)));
      cv::fillConvexPoly(mask, poly, cv::Scalar(0));
    }
    std::vector<double> rt, rd;
    for (size_t j = 0; j < ts.size(); ++j) {
      if (std::fabs(static_cast<double>(ts[j]) - centre) > reach) continue;
      cv::Mat d;
      cv::absdiff(small[j], ref, d);
      rt.push_back(static_cast<double>(ts[j]));
      rd.push_back(cv::mean(d, mask)[0]);
    }
    double e0, e1, r0, r1;
    if (!StillSpan(et, ed, centre, &e0, &e1)) continue;
    if (!StillSpan(rt, rd, static_cast<double>(ts[static_cast<size_t>(p.rgb_frame)]), &r0, &r1)) continue;
    centre_shifts.push_back(0.5 * (e0 + e1) - 0.5 * (r0 + r1));
  }
  if (centre_shifts.empty())
    return Status::InvalidArgument("no pose shows the rig's moves in both cameras (the coarse offset needs them)");
  std::vector<double> sorted = centre_shifts;
  std::sort(sorted.begin(), sorted.end());
  const double best_c = sorted[sorted.size() / 2];
  double spread = 0;
  for (double x : centre_shifts) spread += (x - best_c) * (x - best_c);
  spread = std::sqrt(spread / std::max<size_t>(1, centre_shifts.size() - 1));
  est.coarse_us = best_c;
  est.coarse_spread_us = spread;
  est.coarse_poses = static_cast<int>(centre_shifts.size());

  // Fine: each still frame's board contrast against the share of its exposure on the board.
  const double on = BurstPhase(events, poses, 0, period), off = BurstPhase(events, poses, 1, period);
  est.board_on_phase_us = on;
  est.board_off_phase_us = off;
  std::vector<double> t_frame, v_frame, ratios;
  for (const auto& p : poses) {
    const SquareSamples sq = Squares(p.rgb.corners, board, scale);
    // The sharp view's darker parity is the board's dark squares.
    const auto ref = ParityMeans(small[static_cast<size_t>(p.rgb_frame)], sq);
    const int dark = ref.first < ref.second ? 0 : 1;
    const double lo = std::min(ref.first, ref.second), hi = std::max(ref.first, ref.second);
    if (lo > 0) ratios.push_back(hi / lo);
    std::vector<std::pair<double, double>> tc;
    for (size_t j = 0; j < ts.size(); ++j) {
      const double te = static_cast<double>(ts[j]) + best_c;
      if (te < p.still.t0_us + opt.edge_margin_us || te > p.still.t1_us - opt.edge_margin_us) continue;
      const auto m = ParityMeans(small[j], sq);
      tc.emplace_back(static_cast<double>(ts[j]), dark == 0 ? m.second - m.first : m.first - m.second);
    }
    if (tc.size() < 3) continue;
    std::vector<double> c;
    for (const auto& x : tc) c.push_back(x.second);
    std::sort(c.rbegin(), c.rend());
    const double full = (c[0] + c[1] + c[2]) / 3;  // frames wholly on the board
    if (full <= 0) continue;
    for (const auto& x : tc) t_frame.push_back(x.first), v_frame.push_back(x.second / full);
  }
  est.frames = static_cast<int>(t_frame.size());
  if (est.frames < 8)
    return Status::InvalidArgument("only " + std::to_string(est.frames) + " RGB frames fall inside the still poses");
  // Only frames exposed during a switch (or off the board) tell the phase.
  int partial = 0, dim = 0;
  for (double v : v_frame) partial += v > 0.05 && v < 0.95, dim += v < 0.5;
  if (partial < 2 || dim < 1)
    return Status::InvalidArgument("no RGB frame was exposed during a switch of the screen (" + std::to_string(partial) +
                                   " of " + std::to_string(est.frames) +
                                   " saw it partly): the frames are locked to the blink's phase, so the offset is not "
                                   "observable to better than the flash period; a frame rate that is not a divisor "
                                   "of the blink's frequency sweeps the phases");
  const double P = static_cast<double>(period), E = static_cast<double>(opt.exposure_us);
  // The events mark the start of each switch (a pixel fires at its first threshold
  // crossing, early in the screen's transition); the screen's own switching time,
  // the ramp, is fitted from the frames with the offset.
  // A pixel fires when its log luminance has moved by its threshold C: on a linear
  // switch between the white and dark squares' luminances (ratio k, from the RGB
  // views), that is a fraction (1 - e^-C) k / (k - 1) into a darkening and
  // (e^C - 1) / (k - 1) into a brightening.
  std::sort(ratios.begin(), ratios.end());
  const double k = ratios.empty() ? 10.0 : std::max(1.5, ratios[ratios.size() / 2]);
  const double C = opt.event_threshold;
  const double kappa_on = (1 - std::exp(-C)) * k / (k - 1), kappa_off = (std::exp(C) - 1) / (k - 1);
  est.contrast_ratio = k;
  const auto share = [&](double t, double d, double ramp) {
    return BoardShare(Wrap(t + d, P), on - kappa_on * ramp, off - kappa_off * ramp, P, E, ramp);
  };
  const auto cost = [&](double d, double ramp) {
    double s = 0;
    for (size_t j = 0; j < t_frame.size(); ++j) {
      const double r = v_frame[j] - share(t_frame[j], d, ramp);
      s += r * r;
    }
    return s;
  };
  double d_best = 0, c_best = 1e300, ramp_best = 0;
  const double step = std::max(1.0, P / 2000), ramp_step = std::max(10.0, P / 200);
  for (double ramp = 0; ramp <= std::min(P / 4, 3000.0); ramp += ramp_step)
    for (double d = 0; d < P; d += step) {
      const double c = cost(d, ramp);
      if (c < c_best) c_best = c, d_best = d, ramp_best = ramp;
    }
  for (double ramp = std::max(0.0, ramp_best - ramp_step); ramp <= ramp_best + ramp_step; ramp += ramp_step / 10)
    for (double d = d_best - step; d <= d_best + step; d += 0.25) {
      const double c = cost(d, ramp);
      if (c < c_best) c_best = c, d_best = d, ramp_best = ramp;
    }
  est.ramp_us = ramp_best;
  // Frames that all saw the board fully on or fully off leave the phase free within a range.
  double fisher = 0;
  for (double t : t_frame) {
    const double g = (share(t, d_best + 1, ramp_best) - share(t, d_best - 1, ramp_best)) / 2;
    fisher += g * g;
  }
  est.residual_rms = std::sqrt(c_best / static_cast<double>(t_frame.size()));
  const double s2 = c_best / std::max(1.0, static_cast<double>(t_frame.size()) - 1);
  if (fisher <= 0)
    return Status::InvalidArgument("no RGB frame was exposed during a switch of the screen (the frames are locked to the "
                                   "blink's phase): the offset is not observable to better than the flash period");
  est.std_us = std::sqrt(s2 / fisher);
  // Whole periods from the coarse alignment.
  const double n = std::round((best_c - d_best) / P);
  const double offset = d_best + n * P;
  est.offset_us = static_cast<int64_t>(std::llround(offset));
  est.fine_us = Wrap(d_best + P / 2, P) - P / 2;
  // The median's standard error, about 1.25 sigma / sqrt(n), against a quarter period.
  const double median_error = 1.25 * spread / std::sqrt(static_cast<double>(centre_shifts.size()));
  if (median_error > 0.25 * P)
    est.note = "the poses' still intervals agree between the cameras only to " + std::to_string(std::llround(median_error)) +
               " us: the offset is certain only modulo the flash period of " + std::to_string(period) +
               " us (more poses narrow it)";
  else if (std::fabs(best_c - offset) > 0.35 * P)
    est.note = "the moves' alignment (" + std::to_string(std::llround(best_c)) +
               " us) lies between two whole periods: the offset may be one flash period off";
  progress.report(1.0, "time offset");
  return est;
}

}  // namespace saccade::calib
