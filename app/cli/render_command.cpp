// saccade-cli render INPUT [--at T_US] [--window-us W] [--palette P] -o PNG:
// a picture of the sequence at one time: the event window ending there, the
// RGB frame nearest to it, and the ground-truth (or given) boxes on both.
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "app/cli/commands.h"
#include "engine/core/media.h"
#include "app/cli/input_options.h"
#include "engine/io/boxes.h"
#include "engine/io/frames.h"
#include "engine/repr/event_frame.h"
#include "engine/core/rig.h"
#include "engine/session/sequence.h"
#include "engine/session/session_file.h"

namespace saccade::cli {

namespace {

void DrawBoxes(cv::Mat* img, const std::vector<io::Box>& boxes, double scale) {
  static const cv::Scalar kColors[] = {{66, 143, 255}, {108, 220, 120}, {240, 180, 60}, {200, 90, 240}, {80, 200, 240}};
  for (const auto& b : boxes) {
    const cv::Scalar c = kColors[static_cast<size_t>(std::max<int64_t>(0, b.track_id)) % 5];
    const cv::Rect r(cv::Point(static_cast<int>(b.x * scale), static_cast<int>(b.y * scale)),
                     cv::Point(static_cast<int>((b.x + b.w) * scale), static_cast<int>((b.y + b.h) * scale)));
    cv::rectangle(*img, r, c, 2);
    const std::string label = b.label + (b.track_id >= 0 ? " #" + std::to_string(b.track_id) : "");
    cv::putText(*img, label, r.tl() + cv::Point(2, -5), cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 1, cv::LINE_AA);
  }
}

class RenderCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("render", "Draw the events, the RGB frame and the boxes of a sequence at one time to a PNG");
    sub_->add_option("INPUT", in_, "Session or event recording")->required();
    sub_->add_option("-o,--output", out_, "PNG to write")->required();
    sub_->add_option("--at", at_us_, "Time of the picture on the sensor's clock, us (default: the middle of the recording)");
    sub_->add_flag("--absolute-time", absolute_time_,
                   "Caption the sensor's clock (default: seconds since the recording's start, as the workstation)");
    sub_->add_option("--window-us", window_us_, "Length of the event window ending at --at, us")->capture_default_str();
    sub_->add_option("--palette", palette_, "dark, light, coolwarm or gray")->capture_default_str();
    sub_->add_option("--representation", rep_, "polarity, count, time-surface or linear-time-surface")->capture_default_str();
    sub_->add_option("--boxes", boxes_, "Boxes CSV / NPY to draw (default: the session's ground truth)");
    sub_->add_option("--frames", frames_, "Frames to show beside the events (default: the session's)");
    AddInputOptions(sub_, &input_);
  }

  int Run() override {
    auto palette = repr::ParsePalette(palette_);
    if (!palette.ok()) return Fail(palette.status());
    if (window_us_ <= 0) return Fail(Status::InvalidArgument("--window-us must be positive"));
    auto rec = OpenInput(in_, input_, ctx_.err);
    if (!rec.ok()) return Fail(rec.status());
    std::string boxes_path = boxes_, frames_path = frames_;
    int64_t frames_shift_us = 0;  // the session's frames on the event clock
    if (IsSessionFile(in_)) {
      auto s = ReadSessionFile(in_, input_.open.allow_outside_paths);
      if (!s.ok()) return Fail(s.status());
      if (boxes_path.empty() && s->gt.count("boxes")) boxes_path = s->resolve(s->gt.at("boxes"));
      if (frames_path.empty()) frames_path = s->source("frames");
      std::optional<Rig> rig;
      if (!s->rig.empty()) {
        auto r = ReadRigJson(s->resolve(s->rig));
        if (!r.ok()) return Fail(r.status());
        rig = std::move(r).value();
      }
      frames_shift_us = FramesShiftUs(&*s, rig ? &*rig : nullptr);
    }
    const io::SourceInfo& info = (*rec)->info;
    const int64_t t = at_us_ ? *at_us_ : (info.t_first_us + info.t_last_us) / 2;
    const EventSpan window = (*rec)->events.slice(t - window_us_, t);
    const auto parsed = repr::ParseRepresentation(rep_);
    if (!parsed.ok()) return Fail(Status::InvalidArgument("--" + parsed.status().message()));
    const repr::Representation rep = *parsed;
    cv::Mat events = repr::RepresentationImage(rep, window, info.width, info.height, t, window_us_, *palette);
    std::vector<io::Box> boxes;
    if (!boxes_path.empty()) {
      auto b = io::ReadBoxes(boxes_path);
      if (!b.ok()) return Fail(b.status());
      boxes = std::move(b).value();
    }
    DrawBoxes(&events, io::BoxesNear(boxes, t, "event"), 1.0);
    cv::Mat panel = events;
    if (!frames_path.empty()) {
      auto frames = io::OpenFrames(frames_path);
      if (!frames.ok()) return Fail(frames.status());
      const size_t k = (*frames)->nearest(t - frames_shift_us);
      auto frame = (*frames)->read(k);
      if (!frame.ok()) return Fail(frame.status());
      cv::Mat rgb = *frame;
      if (rgb.channels() == 1) cv::cvtColor(rgb, rgb, cv::COLOR_GRAY2BGR);
      if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U, 255.0 / 65535.0);
      const double scale = static_cast<double>(events.rows) / rgb.rows;
      cv::resize(rgb, rgb, cv::Size(static_cast<int>(rgb.cols * scale), events.rows), 0, 0, cv::INTER_AREA);
      DrawBoxes(&rgb, io::BoxesNear(boxes, (*frames)->timestamps()[k], "rgb"), scale);
      cv::hconcat(events, rgb, panel);
    }
    // The workstation's time base: seconds since the recording's start, the sensor's clock beside it.
    char when[96];
    if (absolute_time_)
      std::snprintf(when, sizeof when, "t = %.6f s (sensor clock)", t * 1e-6);
    else
      std::snprintf(when, sizeof when, "t = %.3f s (sensor clock %lld us)", (t - info.t_first_us) * 1e-6,
                    static_cast<long long>(t));
    const std::string caption = std::string(when) + ", window " + std::to_string(window_us_) + " us, " +
                                std::to_string(window.size()) + " events";
    cv::putText(panel, caption, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    if (Status st = media::WriteImage(out_, panel); !st.ok()) return Fail(st);
    ctx_.out << "wrote " << out_ << " (" << panel.cols << "x" << panel.rows << ", " << window.size() << " events; "
             << when << ")\n";
    return kExitOk;
  }

 private:
  std::string in_, out_, palette_ = "dark", rep_ = "polarity", boxes_, frames_;
  std::optional<int64_t> at_us_;
  int64_t window_us_ = 10000;
  bool absolute_time_ = false;
  InputArgs input_;
};

}  // namespace

std::unique_ptr<Command> MakeRenderCommand(CommandContext ctx) { return std::make_unique<RenderCommand>(ctx); }

}  // namespace saccade::cli
