#include "engine/detect/epcnet.h"

#include <chrono>
#include <optional>

namespace saccade::detect {

namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

io::Box RgbBox(int64_t t, const cv::Rect2d& r, const std::string& label, double score) {
  io::Box b;
  b.t_us = t;
  b.label = label;
  b.x = r.x, b.y = r.y, b.w = r.width, b.h = r.height;
  b.score = score;
  b.camera = "rgb";
  return b;
}

}  // namespace

Result<EpcnetResult> RunEpcnet(const std::vector<WindowProposals>& windows, io::FrameSource& frames, const Rig& rig,
                               ImageDetector& det, const EpcnetOptions& o, const Progress& progress,
                               ImageDetector* proposal_classifier) {
  EpcnetResult r;
  ImageDetector& cls = proposal_classifier ? *proposal_classifier : det;
  if (frames.size() == 0) return Status::InvalidArgument("the comparison needs RGB frames");
  const int64_t shift = o.frames_shift_us.value_or(rig.rgb_time_offset_us);
  for (size_t i = 0; i < windows.size(); ++i) {
    if (!progress.report(static_cast<double>(i) / static_cast<double>(windows.size()), "detecting in RGB frames"))
      return Status::Cancelled();
    const WindowProposals& w = windows[i];
    // Frame times are on the RGB clock; the shift puts them on the event clock.
    const size_t k = frames.nearest(w.t_us - shift);
    auto frame = frames.read(k);
    if (!frame.ok()) return frame.status();
    const int64_t t = frames.timestamps()[k] + shift;
    r.frame_t_us.push_back(t);

    auto t0 = std::chrono::steady_clock::now();
    auto ff = DetectDownscaled(det, *frame, o.full_frame_side);
    if (!ff.ok()) return ff.status();
    r.full_frame_ms.push_back(MsSince(t0));
    for (const auto& d : *ff) r.full_frame.push_back(RgbBox(t, d.box, d.label, d.score));

    std::vector<cv::Rect2d> proposals, crops;
    for (const ClusterBox& c : w.boxes) {
      const auto p = TransferBox(cv::Rect2d(c.x0, c.y0, c.width(), c.height()), rig, o.transfer);
      if (!p) continue;
      proposals.push_back(*p);
      BoxTransfer padded = o.transfer;
      padded.padding_px = o.crop_padding_px;
      crops.push_back(*TransferBox(cv::Rect2d(c.x0, c.y0, c.width(), c.height()), rig, padded));
    }
    t0 = std::chrono::steady_clock::now();
    std::vector<std::vector<ImageDetection>> in_crop;
    for (size_t j = 0; j < crops.size(); ++j) {
      auto found = DetectInCrops(det, *frame, {crops[j]});
      if (!found.ok()) return found.status();
      for (const auto& d : *found) r.crop.push_back(RgbBox(t, d.box, d.label, d.score));
      in_crop.push_back(std::move(found).value());
    }
    r.crop_ms.push_back(MsSince(t0));
    // EPCNet: the proposal keeps its own box and takes the class the classifier
    // gives it, or, for a detector that cannot classify, its best detection in the crop.
    t0 = std::chrono::steady_clock::now();
    for (size_t j = 0; j < proposals.size(); ++j) {
      std::optional<ImageDetection> best;
      if (cls.can_classify()) {
        auto c = cls.Classify(*frame, proposals[j]);
        if (!c.ok()) return c.status();
        best = *c;
      } else {
        for (const auto& d : in_crop[j])
          if (!best || d.score > best->score) best = d;
      }
      if (best) r.epcnet.push_back(RgbBox(t, proposals[j], best->label, best->score));
    }
    r.epcnet_ms.push_back(cls.can_classify() ? MsSince(t0) : r.crop_ms.back());
  }
  progress.report(1.0, "detecting in RGB frames");
  return r;
}

}  // namespace saccade::detect
