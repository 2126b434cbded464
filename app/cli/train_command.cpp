// saccade-cli train-detector SESSION -o MODEL.json: trains the HOG-SVM detector
// (one linear SVM per class, engine/detect/hog_svm.h) on a session's RGB frames
// and their GT boxes, e.g. a simulated session with another seed than the one
// it is evaluated on. `detect --classifier MODEL.json` then uses it.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <map>

#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "engine/core/json_file.h"
#include "engine/detect/hog_svm.h"
#include "engine/io/boxes.h"
#include "engine/io/frames.h"
#include "engine/core/rig.h"
#include "engine/session/session_file.h"

namespace saccade::cli {

namespace {

class TrainDetectorCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("train-detector",
                              "Train the HOG-SVM detector (one linear SVM per class) on a session's RGB frames and GT boxes");
    sub_->add_option("SESSION", in_, "Session with RGB frames and GT boxes (camera rgb)")->required();
    sub_->add_option("-o,--output", out_, "Model file to write (JSON)")->required();
    sub_->add_option("--gt", gt_, "GT boxes CSV / NPY (default: the session's)");
    sub_->add_option("--frame-step", frame_step_, "Use every Nth RGB frame")->capture_default_str()->check(CLI::PositiveNumber);
    sub_->add_option("--gt-tol-us", gt_tol_us_, "GT boxes within this of a frame's time belong to it")->capture_default_str();
    sub_->add_option("--min-visibility", min_visibility_,
                     "GT boxes seen less than this are not examples (and not background)")->capture_default_str();
    sub_->add_option("--min-box-px", train_.min_box_px, "Smallest GT box side used as an example, px")->capture_default_str();
    sub_->add_option("--window", train_.window_long_side, "The window's longer side, px (a multiple of 8)")->capture_default_str();
    sub_->add_option("--negatives", train_.negatives_per_frame, "Random background windows per frame")->capture_default_str();
    sub_->add_option("--jitter", train_.jitter,
                     "Loose copies of each GT box, shifted and scaled by up to this fraction (0: exact boxes only; "
                     "loose copies suit a proposal classifier, exact ones a sliding-window detector)")
        ->capture_default_str();
    sub_->add_option("--hard-rounds", train_.hard_negative_rounds, "Rounds of retraining on false positives")->capture_default_str();
    sub_->add_option("--svm-c", train_.c, "The SVM's soft-margin constant")->capture_default_str();
    sub_->add_option("--split-aspect", train_.split_aspect,
                     "Two components for a class whose boxes' aspect quartiles differ by more than this factor (0: one)")
        ->capture_default_str();
    sub_->add_option("--seed", train_.seed, "Seed of the background windows")->capture_default_str();
    sub_->add_flag("--json", json_, "Print a JSON summary");
  }

  int Run() override {
    auto s = ReadSessionFile(in_, false);
    if (!s.ok()) return Fail(s.status());
    if (s->source("frames").empty()) return Fail(Status::InvalidArgument(in_ + ": the session has no RGB frames"));
    std::string gt_path = gt_;
    if (gt_path.empty() && s->gt.count("boxes")) gt_path = s->resolve(s->gt.at("boxes"));
    if (gt_path.empty()) return Fail(Status::InvalidArgument(in_ + ": no GT boxes (give --gt)"));
    auto gt = io::ReadBoxes(gt_path);
    if (!gt.ok()) return Fail(gt.status());
    int64_t offset = 0;
    if (!s->rig.empty()) {
      auto rig = ReadRigJson(s->resolve(s->rig));
      if (!rig.ok()) return Fail(rig.status());
      offset = rig->rgb_time_offset_us;
    }
    auto frames = io::OpenFrames(s->source("frames"));
    if (!frames.ok()) return Fail(frames.status());
    std::vector<io::Box> rgb;
    for (const io::Box& b : *gt)
      if (b.camera == "rgb") rgb.push_back(b);
    if (rgb.empty()) return Fail(Status::InvalidArgument(gt_path + ": no GT boxes on camera rgb"));

    TerminalProgress progress(ctx_.err, "train-detector");
    std::vector<detect::LabelledFrame> data;
    std::map<std::string, int> examples;
    for (size_t k = 0; k < (*frames)->size(); k += static_cast<size_t>(frame_step_)) {
      if (!progress.progress().report(0.3 * static_cast<double>(k) / static_cast<double>((*frames)->size()), "reading frames"))
        return Fail(Status::Cancelled());
      const int64_t t = (*frames)->timestamps()[k] + offset;
      // The boxes of the GT time nearest the frame, within the tolerance.
      const std::vector<io::Box> near = io::BoxesNear(rgb, t, "rgb", gt_tol_us_);
      if (near.empty()) continue;
      auto img = (*frames)->read(k);
      if (!img.ok()) return Fail(img.status());
      detect::LabelledFrame f;
      f.bgr = *img;
      for (const io::Box& b : near) {
        if (b.w <= 0 || b.h <= 0) continue;
        // Barely visible boxes are neither examples nor background: they stay in
        // the list (the background sampler avoids them) under an unused label.
        f.boxes.emplace_back(b.x, b.y, b.w, b.h);
        f.labels.push_back(b.visibility >= min_visibility_ ? b.label : std::string());
        if (b.visibility >= min_visibility_) ++examples[b.label];
      }
      data.push_back(std::move(f));
    }
    if (data.empty()) return Fail(Status::InvalidArgument(in_ + ": no RGB frame has GT boxes within --gt-tol-us"));
    const Progress train_progress = progress.progress().sub(0.3, 1.0);
    std::vector<detect::HogSvmClassStats> stats;
    auto model = detect::TrainHogSvm(data, train_, train_progress, &stats);
    if (!model.ok()) return Fail(model.status());
    if (Status st = detect::SaveHogSvm(out_, *model); !st.ok()) return Fail(st);
    nlohmann::json j = {{"model", out_}, {"frames", data.size()}, {"classes", nlohmann::json::array()}};
    for (size_t k = 0; k < model->classes.size(); ++k) {
      const detect::HogSvmClass& c = model->classes[k];
      const detect::HogSvmClassStats& st = stats[k];
      j["classes"].push_back({{"label", c.label}, {"window", {c.window.width, c.window.height}}, {"gt_boxes", examples[c.label]},
                              {"positives", st.positives}, {"negatives", st.negatives}, {"hard_negatives", st.hard_negatives},
                              {"positives_right", st.positives_right}, {"negatives_right", st.negatives_right}});
    }
    if (json_) {
      ctx_.out << DumpJson(j, 2) << "\n";
    } else {
      for (size_t k = 0; k < model->classes.size(); ++k) {
        const detect::HogSvmClass& c = model->classes[k];
        const detect::HogSvmClassStats& st = stats[k];
        char line[200];
        std::snprintf(line, sizeof line, "%s: window %dx%d, %d GT boxes; training examples right: %zu/%zu positive, %zu/%zu negative (%zu hard)\n",
                      c.label.c_str(), c.window.width, c.window.height, examples[c.label], st.positives_right, st.positives,
                      st.negatives_right, st.negatives, st.hard_negatives);
        ctx_.out << line;
      }
      ctx_.out << "wrote " << out_ << " (" << data.size() << " frames)\n";
    }
    return 0;
  }

 private:
  std::string in_, out_, gt_;
  int frame_step_ = 3;
  int64_t gt_tol_us_ = 1000;
  double min_visibility_ = 0.5;
  detect::HogSvmTrainOptions train_;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeTrainDetectorCommand(CommandContext ctx) { return std::make_unique<TrainDetectorCommand>(ctx); }

}  // namespace saccade::cli
