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

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = a.size();
  if (n < 3) return 0;
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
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

  // Coarse: the change outside the board between consecutive frames against the
  // events' one-polarity pixels per flash period.
  std::vector<double> bt, bv;
  for (const auto& b : blink) bt.push_back(0.5 * (b.t0_us + b.t1_us)), bv.push_back(b.one_polarity);
  const auto event_motion = [&](double t) {
    if (bt.empty()) return 0.0;
    if (t <= bt.front()) return bv.front();
    if (t >= bt.back()) return bv.back();
    const size_t i = static_cast<size_t>(std::upper_bound(bt.begin(), bt.end(), t) - bt.begin());
    const double w = (t - bt[i - 1]) / (bt[i] - bt[i - 1]);
    return bv[i - 1] * (1 - w) + bv[i] * w;
  };
  std::vector<double> mid, change;
  for (size_t j = 0; j + 1 < ts.size(); ++j) {
    const double tm = 0.5 * (ts[j] + ts[j + 1]);
    // Mask the boards of the two poses nearest in time (enlarged by half about their centre).
    std::vector<std::pair<double, size_t>> near;
    for (size_t k = 0; k < poses.size(); ++k)
      near.emplace_back(std::fabs(0.5 * (poses[k].still.t0_us + poses[k].still.t1_us) - tm), k);
    std::sort(near.begin(), near.end());
    cv::Mat mask(small[j].size(), CV_8U, cv::Scalar(255));
    for (size_t q = 0; q < std::min<size_t>(2, near.size()); ++q) {
      std::vector<cv::Point2f> hull;
      cv::convexHull(poses[near[q].second].rgb.corners, hull);
      cv::Point2f c(0, 0);
      for (const auto& p : hull) c += p;
      c *= 1.f / static_cast<float>(hull.size());
      std::vector<cv::Point> poly;
      for (const auto& p : hull) poly.emplace_back(cv::Point2f((c + (p - c) * 1.5f) * static_cast<float>(scale)));
      cv::fillConvexPoly(mask, poly, cv::Scalar(0));
    }
    cv::Mat d;
    cv::absdiff(small[j], small[j + 1], d);
    mid.push_back(tm);
    change.push_back(cv::mean(d, mask)[0]);
  }
  double best_r = -2, best_c = 0;
  for (int64_t c = -opt.search_us; c <= opt.search_us; c += 500) {
    std::vector<double> e;
    for (double t : mid) e.push_back(event_motion(t + static_cast<double>(c)));
    const double r = Correlation(change, e);
    if (r > best_r) best_r = r, best_c = static_cast<double>(c);
  }
  est.coarse_us = best_c;
  est.coarse_correlation = best_r;

  // Fine: each still frame's board contrast against the share of its exposure on the board.
  const double on = BurstPhase(events, poses, 0, period), off = BurstPhase(events, poses, 1, period);
  est.board_on_phase_us = on;
  est.board_off_phase_us = off;
  std::vector<double> t_frame, v_frame;
  for (const auto& p : poses) {
    const SquareSamples sq = Squares(p.rgb.corners, board, scale);
    // The sharp view's darker parity is the board's dark squares.
    const auto ref = ParityMeans(small[static_cast<size_t>(p.rgb_frame)], sq);
    const int dark = ref.first < ref.second ? 0 : 1;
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
  const double P = static_cast<double>(period), E = static_cast<double>(opt.exposure_us);
  // The events mark the start of each switch (a pixel fires at its first threshold
  // crossing, early in the screen's transition); the screen's own switching time,
  // the ramp, is fitted from the frames with the offset.
  const auto cost = [&](double d, double ramp) {
    double s = 0;
    for (size_t j = 0; j < t_frame.size(); ++j) {
      const double r = v_frame[j] - BoardShare(Wrap(t_frame[j] + d, P), on, off, P, E, ramp);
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
    const double g = (BoardShare(Wrap(t + d_best + 1, P), on, off, P, E, ramp_best) -
                      BoardShare(Wrap(t + d_best - 1, P), on, off, P, E, ramp_best)) / 2;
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
  if (best_r < 0.5)
    est.note = "the rig's moves correlate weakly between the cameras (" + std::to_string(best_r).substr(0, 4) +
               "): the offset is certain only modulo the flash period of " + std::to_string(period) + " us";
  else if (std::fabs(best_c - offset) > 0.35 * P)
    est.note = "the moves' alignment (" + std::to_string(std::llround(best_c)) +
               " us) lies between two whole periods: the offset may be one flash period off";
  progress.report(1.0, "time offset");
  return est;
}

}  // namespace saccade::calib
