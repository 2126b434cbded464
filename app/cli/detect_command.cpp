// saccade-cli detect INPUT --method dbscan: event region proposals (paper 001)
// over a recording; boxes CSV, per-window latency, and COCO AP against GT boxes.
#include <nlohmann/json.hpp>

#include <cstdio>

#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "engine/detect/proposals.h"
#include "engine/eval/coco.h"
#include "engine/eval/coco_boxes.h"
#include "engine/eval/coco_json.h"
#include "engine/eval/ttc_metrics.h"
#include "engine/session/session_file.h"

namespace saccade::cli {

namespace {

class DetectCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("detect", "Detect moving objects in the events: DBSCAN region proposals (paper 001)");
    sub_->add_option("INPUT", in_, "Session or event recording")->required();
    sub_->add_option("--method", method_, "dbscan")->check(CLI::IsMember({"dbscan"}))->capture_default_str();
    sub_->add_option("--window-us", opt_.window_us, "Events per window, us (paper 001: the RGB frame period)")->capture_default_str();
    sub_->add_option("--step-us", opt_.step_us, "Time between window ends, us (default: the window)");
    sub_->add_option("--from", opt_.from_us, "Start of the range, us (default: the first event)");
    sub_->add_option("--to", opt_.to_us, "End of the range, us (default: the last event)");
    sub_->add_option("--eps", opt_.cluster.dbscan.eps, "DBSCAN radius, px")->capture_default_str();
    sub_->add_option("--min-pts", opt_.cluster.dbscan.min_pts, "DBSCAN minPts (the point itself included)")->capture_default_str();
    sub_->add_option("--min-events", opt_.cluster.min_events, "Events a pixel needs in the window to be active")->capture_default_str();
    sub_->add_option("--min-pixels", opt_.cluster.min_pixels, "Smallest cluster kept, pixels")->capture_default_str();
    sub_->add_option("--csv", csv_, "Write the boxes: t_us,track_id,class,x,y,w,h,score,camera");
    sub_->add_option("--gt", gt_, "Ground-truth boxes CSV / NPY (default: the session's)");
    sub_->add_option("--iou", iou_, "IoU thresholds of the AP table besides COCO's 0.50:0.95")->capture_default_str();
    sub_->add_option("--gt-tol-us", gt_tol_us_, "GT boxes are taken at the GT time nearest each window end, within this")
        ->capture_default_str();
    sub_->add_option("--moving-px-s", moving_px_s_, "Evaluate on GT tracks moving at least this fast, px/s (0: all)")
        ->capture_default_str();
    sub_->add_flag("--json", json_, "Print a JSON summary");
    AddInputOptions(sub_, &input_);
  }

  int Run() override {
    auto thresholds = eval::ParseIouThresholds(iou_);
    if (!thresholds.ok()) return Fail(thresholds.status());
    auto rec = OpenInput(in_, input_, ctx_.err);
    if (!rec.ok()) return Fail(rec.status());
    const io::SourceInfo& info = (*rec)->info;
    std::string gt_path = gt_;
    if (gt_path.empty() && IsSessionFile(in_)) {
      auto s = ReadSessionFile(in_, input_.open.allow_outside_paths);
      if (!s.ok()) return Fail(s.status());
      if (s->gt.count("boxes")) gt_path = s->resolve(s->gt.at("boxes"));
    }
    std::vector<io::Box> gt;
    if (!gt_path.empty()) {
      auto g = io::ReadBoxes(gt_path);
      if (!g.ok()) return Fail(g.status());
      gt = std::move(g).value();
    }

    TerminalProgress progress(ctx_.err, "detect");
    auto windows = detect::RunProposals((*rec)->events.span(), info.width, info.height, opt_, progress.progress());
    if (!windows.ok()) return Fail(windows.status());
    const std::vector<io::Box> boxes = detect::ProposalBoxes(*windows);
    if (!csv_.empty()) {
      const Status st = io::WriteBoxesCsv(csv_, boxes);
      if (!st.ok()) return Fail(st);
    }
    std::vector<double> ms;
    std::vector<int64_t> ends;
    for (const auto& w : *windows) ms.push_back(w.cluster_ms), ends.push_back(w.t_us);
    const eval::RuntimeStats rt = eval::RuntimeStatsOf(ms);

    nlohmann::json j = {{"method", method_},
                        {"windows", windows->size()},
                        {"boxes", boxes.size()},
                        {"window_us", opt_.window_us},
                        {"runtime_ms", {{"min", rt.min_ms}, {"mean", rt.mean_ms}, {"max", rt.max_ms}, {"total", rt.total_ms}}}};
    std::vector<std::pair<std::string, double>> table;
    if (!gt.empty()) {
      const std::vector<io::Box> used = moving_px_s_ > 0 ? eval::MovingBoxes(gt, moving_px_s_) : gt;
      const eval::CocoData data = eval::CocoFromFrames(ends, used, boxes, {gt_tol_us_, "event", /*class_agnostic=*/true});
      eval::CocoParams coco;
      auto ev = eval::EvaluateCoco(data, coco);
      if (!ev.ok()) return Fail(ev.status());
      eval::CocoParams low;
      low.iou_thrs = *thresholds;
      auto ev_low = eval::EvaluateCoco(data, low);
      if (!ev_low.ok()) return Fail(ev_low.status());
      nlohmann::json e = nlohmann::json::object();
      for (size_t t = 0; t < ev_low->T; ++t) {
        char key[32];
        std::snprintf(key, sizeof key, "AP@%g", low.iou_thrs[t]);
        e[key] = ev_low->ApAtIou(t);
        table.emplace_back(key, ev_low->ApAtIou(t));
      }
      e["AP"] = ev->stats[0];
      e["AR100"] = ev->stats[8];
      e["gt_boxes"] = data.gt.size();
      e["images"] = data.image_ids.size();
      table.emplace_back("AP@[0.50:0.95]", ev->stats[0]);
      j["eval"] = e;
    }
    if (json_) {
      ctx_.out << j.dump(2) << "\n";
      return kExitOk;
    }
    char line[200];
    std::snprintf(line, sizeof line, "%zu windows of %lld us, %zu boxes; clustering %.3f ms per window (min %.3f, max %.3f)\n",
                  windows->size(), static_cast<long long>(opt_.window_us), boxes.size(), rt.mean_ms, rt.min_ms, rt.max_ms);
    ctx_.out << line;
    if (!csv_.empty()) ctx_.out << "wrote " << csv_ << "\n";
    for (const auto& [k, v] : table) {
      std::snprintf(line, sizeof line, "  %-16s %.3f\n", k.c_str(), v);
      ctx_.out << line;
    }
    return kExitOk;
  }

 private:
  std::string in_, method_ = "dbscan", csv_, gt_, iou_ = "0.1,0.25,0.4,0.5,0.75";
  detect::ProposalOptions opt_;
  int64_t gt_tol_us_ = 1000;
  double moving_px_s_ = 2.0;
  bool json_ = false;
  InputArgs input_;
};

}  // namespace

std::unique_ptr<Command> MakeDetectCommand(CommandContext ctx) { return std::make_unique<DetectCommand>(ctx); }

}  // namespace saccade::cli
