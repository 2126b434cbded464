#include "calibration/event_only.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/blink_latency.h"
#include "calibration/diagnostics.h"

namespace saccade::calib {

namespace {

// Variance of the signed rate folded over `period` (in bins) into `phases` phase bins.
double FoldedVariance(const std::vector<double>& s, double period, int phases) {
  std::vector<double> sum(static_cast<size_t>(phases), 0.0);
  std::vector<int> n(static_cast<size_t>(phases), 0);
  for (size_t i = 0; i < s.size(); ++i) {
    const double ph = std::fmod(static_cast<double>(i) + 0.5, period) / period;
    const size_t k = std::min(static_cast<size_t>(ph * phases), static_cast<size_t>(phases - 1));
    sum[k] += s[i];
    ++n[k];
  }
  double mean = 0, var = 0;
  int used = 0;
  for (int k = 0; k < phases; ++k)
    if (n[static_cast<size_t>(k)]) mean += sum[static_cast<size_t>(k)] / n[static_cast<size_t>(k)], ++used;
  if (used == 0) return 0;
  mean /= used;
  for (int k = 0; k < phases; ++k)
    if (n[static_cast<size_t>(k)]) {
      const double d = sum[static_cast<size_t>(k)] / n[static_cast<size_t>(k)] - mean;
      var += d * d;
    }
  return var / used;
}

std::string Ms(int64_t us) { return std::to_string(us / 1000) + "." + std::to_string((us % 1000) / 100) + " ms"; }

}  // namespace

const char* CornerSourceName(CornerSource s) {
  switch (s) {
    case CornerSource::kAuto: return "auto";
    case CornerSource::kShare: return "share";
    case CornerSource::kLatency: return "latency";
  }
  return "?";
}

std::optional<CornerSource> ParseCornerSource(const std::string& name) {
  for (CornerSource s : {CornerSource::kAuto, CornerSource::kShare, CornerSource::kLatency})
    if (name == CornerSourceName(s)) return s;
  return std::nullopt;
}

Result<BlinkPeriod> EstimateBlinkPeriod(const EventSpan& all, int64_t min_us, int64_t max_us) {
  if (all.size() < 100) return Status::Failure("too few events (" + std::to_string(all.size()) + ") to see a blink");
  // At most the first 20 s: enough periods, and the autocorrelation stays small.
  const int64_t t0 = all.front().t_us;
  const EventSpan events = all.slice(t0, t0 + 20000000);
  const int64_t span = events.back().t_us - t0 + 1;
  const int64_t bin = std::max<int64_t>(50, min_us / 40);
  const size_t n = static_cast<size_t>(span / bin + 1);
  std::vector<double> s(n, 0.0);
  for (const Event& e : events) s[static_cast<size_t>((e.t_us - t0) / bin)] += e.polarity ? 1.0 : -1.0;
  double mean = 0;
  for (double v : s) mean += v;
  mean /= static_cast<double>(n);
  for (double& v : s) v -= mean;
  // Autocorrelation by FFT (zero-padded, so it is linear, not circular).
  const int m = cv::getOptimalDFTSize(static_cast<int>(2 * n));
  cv::Mat x = cv::Mat::zeros(1, m, CV_64F);
  for (size_t i = 0; i < n; ++i) x.at<double>(0, static_cast<int>(i)) = s[i];
  cv::Mat f, power, r;
  cv::dft(x, f, cv::DFT_COMPLEX_OUTPUT);
  cv::mulSpectrums(f, f, power, 0, true);
  cv::idft(power, r, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  const double r0 = r.at<double>(0, 0) / static_cast<double>(n);
  if (r0 <= 0) return Status::Failure("the ON and OFF events are balanced in every instant: no blink to measure");
  const size_t lo = static_cast<size_t>(std::max<int64_t>(2, min_us / bin));
  const size_t hi = std::min(static_cast<size_t>(max_us / bin), n / 2);
  if (hi <= lo + 2)
    return Status::Failure("the events span " + Ms(span) + ", too short to measure a flash period of at least " + Ms(min_us) +
                           " (two periods are needed)");
  std::vector<double> rn(hi + 2, 0.0);
  for (size_t l = lo - 1; l <= hi + 1 && l < n; ++l)
    rn[l] = r.at<double>(0, static_cast<int>(l)) / static_cast<double>(n - l) / r0;
  // A smooth rate correlates with itself at any short lag: peaks count only after
  // the autocorrelation has first turned negative (half a period of an ON / OFF blink).
  size_t from = lo;
  while (from <= hi && rn[from] >= 0) ++from;
  // The strongest peak, or the shortest of its sub-multiples that is nearly as
  // strong (the strongest may be a multiple of the period).
  double best = -1;
  size_t at = 0;
  for (size_t l = from; l <= hi; ++l)
    if (rn[l] >= rn[l - 1] && rn[l] >= rn[l + 1] && rn[l] > best) best = rn[l], at = l;
  if (best < 0.3)
    return Status::Failure("no periodic blink between " + Ms(min_us) + " and " + Ms(max_us) +
                           " (the ON-minus-OFF rate correlates at most " + std::to_string(std::max(best, 0.0)).substr(0, 4) +
                           " with itself): is the pattern flashing?");
  // The shortest lag nearly as strong as the best that is the highest point within
  // a tenth of itself either side (so neither a wiggle of noise nor a multiple).
  size_t lag = at;
  for (size_t l = from; l < at; ++l) {
    if (rn[l] < 0.8 * best) continue;
    const size_t w = std::max<size_t>(1, l / 10);
    bool top = true;
    for (size_t m = l > w ? l - w : 0; m <= std::min(l + w, hi + 1) && top; ++m) top = rn[m] <= rn[l];
    if (top) {
      lag = l;
      break;
    }
  }
  // Epoch folding refines the lag to a fraction of a bin.
  double p_best = static_cast<double>(lag), v_best = -1;
  for (int k = -300; k <= 300; ++k) {
    const double p = static_cast<double>(lag) * (1.0 + 0.0001 * k);
    const double v = FoldedVariance(s, p, 64);
    if (v > v_best) v_best = v, p_best = p;
  }
  BlinkPeriod out;
  out.period_us = static_cast<int64_t>(std::llround(p_best * static_cast<double>(bin)));
  out.strength = rn[lag];
  return out;
}

cv::Mat BlinkBoardImage(const EventSpan& events, int width, int height, const std::vector<BlinkFrame>& frames,
                                  const StillInterval& still) {
  cv::Mat count = cv::Mat::zeros(height, width, CV_32F);
  std::vector<uint8_t> seen(static_cast<size_t>(width) * static_cast<size_t>(height));
  for (size_t k : still.frames) {
    std::fill(seen.begin(), seen.end(), 0);
    for (const Event& e : events.slice(frames[k].t0_us, frames[k].t1_us))
      if (e.x < width && e.y < height) seen[static_cast<size_t>(e.y) * static_cast<size_t>(width) + e.x] |= e.polarity ? 1 : 2;
    for (int y = 0; y < height; ++y) {
      float* row = count.ptr<float>(y);
      const uint8_t* sr = seen.data() + static_cast<size_t>(y) * static_cast<size_t>(width);
      for (int x = 0; x < width; ++x) row[x] += sr[x] == 3 ? 1.f : 0.f;
    }
  }
  cv::Mat img;
  count.convertTo(img, CV_8U, -255.0 / std::max<size_t>(1, still.frames.size()), 255.0);
  return img;
}

CornerView DetectBoardInBlinkImage(const cv::Mat& image, const CheckerboardOptions& board, Detector detector,
                                   const std::string& name) {
  // Small images are searched enlarged (the detectors find little 5-10 px squares
  // unreliably), at three scales in turn: on the DVS128 poses each scale alone
  // missed a board that another found.
  const int side = std::min(image.cols, image.rows);
  std::vector<int> scales;
  for (int s : {3, 2, 4, 1})
    if (side * s <= 1200 && (s == 1 || side < 400)) scales.push_back(s);
  // Pixels of the steady squares that blinked now and then (noise, a screen's own
  // flicker) speckle the image: it is tried as it is, median-filtered, and last as
  // the majority image (blinked in at least half the periods) smoothed after
  // enlarging, so that the detector sees edges rather than pixel steps.
  cv::Mat clean, majority;
  cv::medianBlur(image, clean, 3);
  cv::threshold(clean, majority, 127, 255, cv::THRESH_BINARY);
  CornerView v;
  int scale = 1;
  for (const cv::Mat* img : {&image, static_cast<const cv::Mat*>(&clean), static_cast<const cv::Mat*>(&majority)}) {
    for (int s : scales) {
      cv::Mat big = *img;
      if (s > 1) cv::resize(*img, big, cv::Size(), s, s, cv::INTER_CUBIC);
      if (img == &majority && s > 1) cv::GaussianBlur(big, big, cv::Size(), 0.5 * s);
      v = DetectCorners(big, board, detector, name, CornerRefinement::kSectorBased);
      scale = s;
      if (v.found) break;
    }
    if (v.found) break;
  }
  v.image_size = image.size();
  if (!v.found || scale == 1) return v;
  // resize maps a source pixel centre x to scale * (x + 0.5) - 0.5.
  for (auto& p : v.corners) p = (p + cv::Point2f(0.5f, 0.5f)) * (1.f / static_cast<float>(scale)) - cv::Point2f(0.5f, 0.5f);
  v.sharpness_px /= scale;
  return v;
}

Result<CornerChoice> CalibrateWithBestCorners(const std::vector<CornerView>& share,
                                              const std::vector<std::vector<CornerView>>& by_lead,
                                              const CheckerboardOptions& board, const MonoOptions& options,
                                              CornerSource want) {
  auto mono = CalibrateMono(share, board, options);
  if (!mono.ok()) return mono.status();
  CornerChoice out;
  out.fits.share_rms_px = mono->rms_px;
  out.corners = share;
  if (want != CornerSource::kShare && !by_lead.empty()) {
    // Each lead's corners; the one the camera model fits best competes with the share image's.
    std::optional<MonoResult> best;
    size_t best_lead = 0;
    Status failed = Status::Ok();
    for (size_t l = 0; l < by_lead.size() && l < LatencyLeads().size(); ++l) {
      auto refined = CalibrateMono(by_lead[l], board, options);
      if (!refined.ok()) {
        failed = refined.status();
        continue;
      }
      if (!best || refined->rms_px < best->rms_px) best = std::move(refined).value(), best_lead = l;
    }
    if (best) {
      out.fits.latency_rms_px = best->rms_px;
      out.fits.lead = LatencyLeads()[best_lead];
      if (want == CornerSource::kLatency || best->rms_px < mono->rms_px) {
        out.mono = std::move(*best);
        out.fits.used = CornerSource::kLatency;
        out.corners = by_lead[best_lead];
        return out;
      }
    } else if (want == CornerSource::kLatency) {
      return Status(failed.code(), "with the latency-refined corners: " + failed.message());
    }
  } else if (want == CornerSource::kLatency) {
    return Status::InvalidArgument("no view's corners could be refined on its latency image (too few events per "
                                   "switch to time them)");
  }
  out.mono = std::move(mono).value();
  return out;
}

std::string DescribeCornerFits(const CornerFits& c) {
  const auto px = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f px", v);
    return std::string(b);
  };
  std::string s = c.used == CornerSource::kLatency ? "corners refined on the pixels' delays" : "corners of the share image";
  if (c.latency_rms_px > 0)
    s += " (RMS " + px(c.share_rms_px) + " with the share image's, " + px(c.latency_rms_px) + " refined on the delays)";
  return s;
}

Result<EventCalibration> CalibrateEventCamera(const std::vector<EventRecordingInput>& recordings,
                                              const CheckerboardOptions& board, const EventCalibrationOptions& opt,
                                              const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(board.Check());
  if (recordings.empty()) return Status::InvalidArgument("no recordings to calibrate from");
  EventCalibration out;
  std::vector<CornerView> corner_views;
  // latency_views[l][i]: corner_views[i] refined on the latency image of lead LatencyLeads()[l].
  std::vector<std::vector<CornerView>> latency_views(LatencyLeads().size());
  std::vector<size_t> view_of;  // corner_views[i] belongs to out.views[view_of[i]]
  const int width = recordings.front().width, height = recordings.front().height;
  for (size_t r = 0; r < recordings.size(); ++r) {
    const EventRecordingInput& in = recordings[r];
    if (in.width != width || in.height != height)
      return Status::InvalidArgument(in.source + " is " + std::to_string(in.width) + "x" + std::to_string(in.height) +
                                     ", " + recordings.front().source + " " + std::to_string(width) + "x" +
                                     std::to_string(height) + ": one camera's recordings must share a sensor");
    const Progress part = progress.sub(static_cast<double>(r) / recordings.size(), (r + 0.9) / recordings.size());
    if (!part.report(0, "blink of " + in.source)) return Status::Cancelled("calibration cancelled");
    BlinkOptions blink = opt.blink;
    // A board on a small sensor covers few pixels: at least 2 % of the sensor must blink.
    blink.min_blinking_pixels = std::min(blink.min_blinking_pixels, std::max(20, width * height / 50));
    if (opt.estimate_period) {
      auto period = EstimateBlinkPeriod(in.events);
      if (!period.ok()) {
        EventCalibrationView v;
        v.name = v.source = in.source;
        v.note = period.status().message();
        out.views.push_back(std::move(v));
        continue;
      }
      blink.period_us = period->period_us;
    }
    const auto frames = BlinkFrames(in.events, width, height, blink, part.sub(0, 0.8));
    std::vector<StillInterval> stills = StillIntervals(frames, blink);
    std::string whole_note;
    if (stills.empty()) {
      // A short recording of one pose: all its usable periods.
      StillInterval all;
      for (size_t k = 0; k < frames.size(); ++k)
        if (frames[k].usable) all.frames.push_back(k);
      if (all.frames.size() >= 2) {
        all.t0_us = frames[all.frames.front()].t0_us;
        all.t1_us = frames[all.frames.back()].t1_us;
        stills.push_back(all);
        whole_note = "no still run of " + Ms(blink.min_still_us) + ": all its usable flash periods taken as one pose";
      }
    }
    if (stills.empty()) {
      size_t usable = 0;
      for (const auto& f : frames) usable += f.usable;
      EventCalibrationView v;
      v.name = v.source = in.source;
      v.period_us = blink.period_us;
      v.note = "no blinking board: " + std::to_string(usable) + " of " + std::to_string(frames.size()) + " flash periods of " +
               Ms(blink.period_us) + " had enough pixels firing both polarities";
      out.views.push_back(std::move(v));
      continue;
    }
    for (size_t s = 0; s < stills.size(); ++s) {
      EventCalibrationView v;
      v.source = in.source;
      v.name = stills.size() == 1 ? in.source : in.source + "@" + std::to_string(stills[s].t0_us / 1000) + "ms";
      v.t0_us = stills[s].t0_us;
      v.t1_us = stills[s].t1_us;
      v.period_us = blink.period_us;
      v.periods = static_cast<int>(stills[s].frames.size());
      v.note = whole_note;
      v.image = BlinkBoardImage(in.events, width, height, frames, stills[s]);
      v.corners = DetectBoardInBlinkImage(v.image, board, opt.detector, v.name);
      if (!v.corners.found)
        v.note = "the " + std::to_string(board.inner_cols) + "x" + std::to_string(board.inner_rows) +
                 " board was not found in the blink image";
      corner_views.push_back(v.corners);
      view_of.push_back(out.views.size());
      BlinkDelays delays;
      if (v.corners.found && opt.corners != CornerSource::kShare)
        delays = MeasureBlinkDelays(in.events, width, height, frames, stills[s]);
      bool refined = false;
      for (size_t l = 0; l < latency_views.size(); ++l) {
        latency_views[l].push_back(v.corners);
        if (!delays.empty())
          refined |= RefineCornersByLatency(LatencyImage(delays, LatencyLeads()[l]),
                                            cv::Size(board.inner_cols, board.inner_rows), &latency_views[l].back().corners);
      }
      out.latency_views += refined;
      out.views.push_back(std::move(v));
    }
  }
  if (!progress.report(0.9, "calibration")) return Status::Cancelled("calibration cancelled");
  MonoOptions mono_options = opt.mono;
  const size_t found = static_cast<size_t>(
      std::count_if(corner_views.begin(), corner_views.end(), [](const CornerView& v) { return v.found; }));
  if (found < opt.few_views && !opt.full_distortion && mono_options.model == DistortionModel::kRadTan &&
      !(mono_options.fix_k3 && mono_options.zero_tangential)) {
    mono_options.fix_k3 = mono_options.zero_tangential = true;
    out.model_note = std::to_string(found) + " views are few for five distortion coefficients: k3, p1 and p2 held at zero";
  }
  if (out.latency_views == 0) latency_views.clear();
  auto choice = CalibrateWithBestCorners(corner_views, latency_views, board, mono_options, opt.corners);
  if (!choice.ok()) {
    std::string why;
    for (const auto& v : out.views)
      if (!v.note.empty() && !v.corners.found) why += "; " + v.name + ": " + v.note;
    return Status(choice.status().code(), choice.status().message() + why);
  }
  out.corner_fits = choice->fits;
  for (size_t i = 0; i < choice->corners.size(); ++i) out.views[view_of[i]].corners = choice->corners[i];
  out.mono = std::move(choice->mono);
  for (auto& v : out.views) {
    const auto it = std::find(out.mono.views.begin(), out.mono.views.end(), v.name);
    if (it == out.mono.views.end()) continue;
    const size_t i = static_cast<size_t>(it - out.mono.views.begin());
    v.used = true;
    v.rms_px = out.mono.per_view_rms_px[i];
    v.mean_px = out.mono.per_view_mean_px[i];
  }
  std::vector<CornerView> used;
  for (const auto& v : out.views)
    if (v.used) used.push_back(v.corners);
  out.coverage = CoverageMap(used, cv::Size(width, height), 8, 8);
  out.coverage_fraction = CoverageFraction(out.coverage);
  progress.report(1.0, "done");
  return out;
}

namespace {

cv::Point ToCanvas(const cv::Point2f& p, int scale) {
  return cv::Point(static_cast<int>(std::lround((p.x + 0.5f) * scale - 0.5f)),
                   static_cast<int>(std::lround((p.y + 0.5f) * scale - 0.5f)));
}

std::vector<cv::Point3f> BoardPoints(const CheckerboardOptions& board) {
  std::vector<cv::Point3f> obj;
  for (const auto& c : board.corner_positions())
    obj.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
  return obj;
}

}  // namespace

cv::Mat DrawEventView(const EventCalibrationView& view, const EventCalibration& cal, const CheckerboardOptions& board,
                      int scale) {
  cv::Mat big, bgr;
  if (view.image.empty()) return {};
  cv::resize(view.image, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  cv::cvtColor(big, bgr, cv::COLOR_GRAY2BGR);
  if (!view.corners.found) return bgr;
  const auto& c = view.corners.corners;
  for (size_t i = 0; i < c.size(); ++i)
    cv::circle(bgr, ToCanvas(c[i], scale), scale + 1, i == 0 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 200, 0), 2, cv::LINE_AA);
  const auto it = std::find(cal.mono.views.begin(), cal.mono.views.end(), view.name);
  if (it != cal.mono.views.end()) {
    const size_t i = static_cast<size_t>(it - cal.mono.views.begin());
    const CameraModel& cam = cal.mono.camera;
    const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
    std::vector<cv::Point2f> proj;
    if (cam.distortion_model() == DistortionModel::kEquidistant) {
      std::vector<cv::Point3f> o = BoardPoints(board);
      cv::fisheye::projectPoints(o, proj, cal.mono.rvecs[i], cal.mono.tvecs[i], K, cam.distortion_coeffs());
    } else {
      cv::projectPoints(BoardPoints(board), cal.mono.rvecs[i], cal.mono.tvecs[i], K, cam.distortion_coeffs(), proj);
    }
    for (const auto& p : proj) cv::drawMarker(bgr, ToCanvas(p, scale), cv::Scalar(255, 0, 255), cv::MARKER_CROSS, scale * 2, 2);
  }
  return bgr;
}

cv::Mat DrawEventCoverage(const EventCalibration& cal, int width, int height, int scale) {
  cv::Mat canvas(height * scale, width * scale, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Mat& cov = cal.coverage;
  if (!cov.empty())
    for (int r = 0; r < cov.rows; ++r)
      for (int k = 0; k < cov.cols; ++k) {
        const cv::Rect cell(k * canvas.cols / cov.cols, r * canvas.rows / cov.rows, canvas.cols / cov.cols,
                            canvas.rows / cov.rows);
        if (cov.at<int>(r, k) == 0) canvas(cell).setTo(cv::Scalar(225, 225, 225));
        cv::rectangle(canvas, cell, cv::Scalar(190, 190, 190), 1);
      }
  static const cv::Scalar kColours[] = {{200, 60, 0}, {0, 140, 255}, {40, 160, 40}, {180, 0, 180},
                                        {0, 0, 220},  {140, 110, 0}, {90, 90, 90},  {0, 180, 180}};
  int n = 0;
  for (const auto& v : cal.views) {
    if (!v.used) continue;
    const cv::Scalar col = kColours[n++ % 8];
    for (const auto& p : v.corners.corners) cv::circle(canvas, ToCanvas(p, scale), std::max(2, scale / 2), col, cv::FILLED, cv::LINE_AA);
  }
  return canvas;
}

}  // namespace saccade::calib
