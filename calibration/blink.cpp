#include "calibration/blink.h"

#include "calibration/blink_latency.h"

#include <algorithm>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

namespace saccade::calib {

std::vector<BlinkFrame> BlinkFrames(const EventSpan& events, int width, int height, const BlinkOptions& opt,
                                    const Progress& progress) {
  std::vector<BlinkFrame> out;
  if (events.empty() || opt.period_us <= 0) return out;
  // Windows start at the quietest phase of the flash cycle (from the events of the
  // first seconds folded over one period), so that each holds one whole switch to
  // the board and one whole switch back; a window starting inside a switch would
  // split its pixels' events between two windows.
  const int64_t first = events.front().t_us, t_end = events.back().t_us + 1;
  constexpr int kBins = 50;
  std::vector<size_t> folded(kBins, 0);
  for (const Event& e : events.slice(first, first + std::max<int64_t>(opt.period_us * 20, 2000000)))
    ++folded[static_cast<size_t>(((e.t_us - first) % opt.period_us) * kBins / opt.period_us)];
  const int64_t quiet = static_cast<int64_t>(std::min_element(folded.begin(), folded.end()) - folded.begin()) *
                        opt.period_us / kBins;
  const int64_t t_begin = first + quiet - opt.period_us;
  std::vector<uint8_t> seen(static_cast<size_t>(width) * static_cast<size_t>(height));
  for (int64_t t0 = t_begin; t0 < t_end; t0 += opt.period_us) {
    if (!progress.report(static_cast<double>(t0 - t_begin) / static_cast<double>(t_end - t_begin), "blink masks")) break;
    std::fill(seen.begin(), seen.end(), 0);
    for (const Event& e : events.slice(t0, t0 + opt.period_us))
      if (e.x < width && e.y < height) seen[static_cast<size_t>(e.y) * static_cast<size_t>(width) + e.x] |= e.polarity ? 1 : 2;
    BlinkFrame f;
    f.t0_us = t0;
    f.t1_us = t0 + opt.period_us;
    cv::Mat mask(height, width, CV_8U);
    for (int y = 0; y < height; ++y) {
      uchar* row = mask.ptr<uchar>(y);
      const uint8_t* s = seen.data() + static_cast<size_t>(y) * static_cast<size_t>(width);
      for (int x = 0; x < width; ++x) {
        row[x] = s[x] == 3 ? 255 : 0;
        f.blinking += s[x] == 3;
        f.one_polarity += s[x] == 1 || s[x] == 2;
      }
    }
    if (opt.median_ksize >= 3) cv::medianBlur(mask, f.mask, opt.median_ksize);
    else f.mask = mask;
    f.usable = f.blinking >= opt.min_blinking_pixels &&
               f.one_polarity <= opt.max_one_polarity_ratio * static_cast<double>(f.blinking);
    out.push_back(std::move(f));
  }
  return out;
}

namespace {

double Iou(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat i, u;
  cv::bitwise_and(a, b, i);
  cv::bitwise_or(a, b, u);
  const int nu = cv::countNonZero(u);
  return nu > 0 ? static_cast<double>(cv::countNonZero(i)) / nu : 0.0;
}

}  // namespace

namespace {

cv::Mat MajorityMask(const std::vector<BlinkFrame>& frames, const std::vector<size_t>& idx) {
  cv::Mat votes = cv::Mat::zeros(frames[idx.front()].mask.size(), CV_32S);
  for (size_t k : idx) {
    cv::Mat m;
    frames[k].mask.convertTo(m, CV_32S, 1.0 / 255);
    votes += m;
  }
  return votes > static_cast<int>(idx.size() / 2);
}

}  // namespace

std::vector<StillInterval> StillIntervals(const std::vector<BlinkFrame>& frames, const BlinkOptions& opt) {
  // Runs: consecutive usable masks that agree (IoU >= still_iou) with the previous
  // one and with the run's first (a slow move drifts past the latter), tolerating up
  // to max_misses others in a row (a flash caught badly). Then each run keeps only the
  // frames that agree with its majority mask to still_iou_strict, which cuts off the
  // slow start and end of a move (the rig eases in and out of a pose).
  std::vector<StillInterval> out;
  std::vector<size_t> run;
  int misses = 0;
  const auto flush = [&] {
    if (run.size() >= 2) {
      const cv::Mat majority = MajorityMask(frames, run);
      StillInterval s;
      for (size_t k : run)
        if (Iou(majority, frames[k].mask) >= opt.still_iou_strict) s.frames.push_back(k);
      if (!s.frames.empty()) {
        s.t0_us = frames[s.frames.front()].t0_us;
        s.t1_us = frames[s.frames.back()].t1_us;
        if (s.t1_us - s.t0_us >= opt.min_still_us) out.push_back(s);
      }
    }
    run.clear();
    misses = 0;
  };
  for (size_t i = 0; i < frames.size(); ++i) {
    const BlinkFrame& f = frames[i];
    if (!run.empty()) {
      if (f.usable && Iou(frames[run.back()].mask, f.mask) >= opt.still_iou &&
          Iou(frames[run.front()].mask, f.mask) >= opt.still_iou) {
        run.push_back(i);
        misses = 0;
        continue;
      }
      if (++misses <= opt.max_misses) continue;
      flush();
    }
    if (f.usable) run.push_back(i);
  }
  flush();
  return out;
}

cv::Mat EventViewImage(const std::vector<BlinkFrame>& frames, const StillInterval& still, int median_ksize) {
  cv::Mat majority = MajorityMask(frames, still.frames);
  if (median_ksize >= 3) cv::medianBlur(majority, majority, median_ksize);
  cv::Mat view;
  cv::bitwise_not(majority, view);  // the flashing (dark) squares dark, the rest white
  return view;
}

Result<std::vector<PosePair>> ExtractPosePairs(const EventSpan& events, int width, int height, io::FrameSource* frames,
                                               const CheckerboardOptions& board, const BlinkOptions& opt,
                                               Detector detector, const Progress& progress,
                                               std::vector<BlinkFrame>* blink_out) {
  auto blink = BlinkFrames(events, width, height, opt, progress.sub(0, 0.5));
  if (progress.cancelled()) return Status::Cancelled("calibration cancelled");
  const auto stills = StillIntervals(blink, opt);
  if (stills.empty())
    return Status::InvalidArgument("no still interval with a blinking pattern was found (" + std::to_string(blink.size()) +
                                   " flash periods of " + std::to_string(opt.period_us) +
                                   " us): check --blink-period-us and that the rig was held still");
  std::vector<PosePair> out;
  for (size_t s = 0; s < stills.size(); ++s) {
    progress.sub(0.5, 1.0).report(static_cast<double>(s) / static_cast<double>(stills.size()), "corners");
    if (progress.cancelled()) return Status::Cancelled("calibration cancelled");
    PosePair p;
    p.still = stills[s];
    p.rgb_time_offset_us = opt.rgb_time_offset_us;
    const std::string name = "pose" + std::to_string(s + 1) + "@" + std::to_string(p.still.t0_us / 1000) + "ms";
    p.event_image = EventViewImage(blink, p.still, opt.median_ksize);
    p.event = DetectCorners(p.event_image, board, detector, name, CornerRefinement::kSectorBased);
    if (opt.latency_corners && p.event.found) {
      const BlinkDelays delays = MeasureBlinkDelays(events, width, height, blink, p.still);
      bool refined = false;
      for (double lead : LatencyLeads()) {
        p.event_by_lead.push_back(p.event);
        if (!delays.empty())
          refined |= RefineCornersByLatency(LatencyImage(delays, lead), cv::Size(board.inner_cols, board.inner_rows),
                                            &p.event_by_lead.back().corners);
      }
      if (!refined) p.event_by_lead.clear();
    }
    p.rgb.name = name;
    if (frames) {
      const auto& ts = frames->timestamps();
      const int64_t mid = (p.still.t0_us + p.still.t1_us) / 2;
      std::vector<size_t> candidates;
      for (size_t k = 0; k < ts.size(); ++k) {
        const int64_t t = ts[k] + opt.rgb_time_offset_us;
        if (t >= p.still.t0_us + opt.edge_margin_us && t <= p.still.t1_us - opt.edge_margin_us) candidates.push_back(k);
      }
      std::sort(candidates.begin(), candidates.end(), [&](size_t a, size_t b) {
        return std::llabs(ts[a] + opt.rgb_time_offset_us - mid) < std::llabs(ts[b] + opt.rgb_time_offset_us - mid);
      });
      if (candidates.size() > static_cast<size_t>(std::max(1, opt.rgb_candidates)))
        candidates.resize(static_cast<size_t>(std::max(1, opt.rgb_candidates)));
      double best = 1e30;
      for (size_t k : candidates) {
        const int64_t t = ts[k] + opt.rgb_time_offset_us;
        auto img = frames->read(k);
        if (!img.ok()) return Status::InvalidArgument("RGB frame " + std::to_string(k) + ": " + img.status().message());
        CornerView v = DetectCorners(*img, board, detector, name);
        if (v.found && v.sharpness_px < best) {
          best = v.sharpness_px;
          p.rgb = std::move(v);
          p.rgb_t_us = t;
          p.rgb_frame = static_cast<int64_t>(k);
        }
      }
    }
    out.push_back(std::move(p));
  }
  if (blink_out) *blink_out = std::move(blink);
  return out;
}

}  // namespace saccade::calib
