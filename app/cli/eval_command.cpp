// saccade-cli eval coco --gt GT --dt DT: COCO bounding-box AP the way
// pycocotools computes and prints it. GT and detections are COCO JSON, or
// timestamp-keyed boxes (CSV / NPY) evaluated with a time tolerance.
#include <nlohmann/json.hpp>

#include <sstream>

#include "engine/core/json_file.h"
#include "app/cli/commands.h"
#include "engine/core/atomic_file.h"
#include "engine/eval/coco.h"
#include "engine/eval/coco_boxes.h"
#include "engine/eval/coco_json.h"

namespace saccade::cli {

namespace {

bool IsBoxFile(const std::string& path) {
  auto ends = [&](const char* e) {
    const std::string s(e);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  return ends(".csv") || ends(".npy");
}

Result<std::vector<int>> ParseMaxDets(const std::string& spec) {
  std::vector<int> out;
  std::stringstream ss(spec);
  for (std::string p; std::getline(ss, p, ',');) {
    size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(p, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != p.size() || v < 0) return Status::InvalidArgument("--max-dets: '" + p + "' is not a count");
    out.push_back(v);
  }
  if (out.size() < 3) return Status::InvalidArgument("--max-dets needs three counts or more, e.g. 1,10,100");
  return out;
}

class EvalCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("eval", "Evaluate detections against ground truth");
    sub_->require_subcommand(1);
    coco_ = sub_->add_subcommand("coco", "COCO bounding-box AP / AR, as pycocotools computes and prints them");
    coco_->add_option("--gt", gt_, "Ground truth: COCO dataset JSON, or boxes CSV / NPY (each GT time is one image)")->required();
    coco_->add_option("--dt", dt_, "Detections: COCO result list or COCO-style dict, or boxes CSV / NPY")->required();
    coco_->add_option("--iou", iou_, "IoU thresholds: FROM:STEP:TO or a list (paper 001: 0.1,0.25,0.4)")->capture_default_str();
    coco_->add_option("--max-dets", max_dets_, "Detections kept per image, at least three counts")->capture_default_str();
    coco_->add_option("--time-tol-us", tol_us_, "Boxes input: a detection counts for GT times within this, us")->capture_default_str();
    coco_->add_option("--camera", camera_, "Boxes input: only the boxes of this camera (event or rgb)");
    coco_->add_flag("--no-cats", no_cats_, "Ignore categories (pycocotools' useCats = 0)");
    coco_->add_option("--coco-data", coco_data_, "Also write the evaluated GT and detections as one JSON (for pooling)");
    coco_->add_flag("--json", json_, "Print the figures as JSON instead of the summary lines");
  }

  int Run() override {
    auto iou = eval::ParseIouThresholds(iou_);
    if (!iou.ok()) return Fail(iou.status());
    auto md = ParseMaxDets(max_dets_);
    if (!md.ok()) return Fail(md.status());
    eval::CocoParams p;
    p.iou_thrs = *iou;
    p.max_dets = *md;
    p.use_cats = !no_cats_;

    eval::CocoData data;
    if (IsBoxFile(gt_) != IsBoxFile(dt_))
      return Fail(Status::InvalidArgument("--gt and --dt must both be COCO JSON or both be boxes files (CSV / NPY)"));
    if (IsBoxFile(gt_)) {
      auto gt = io::ReadBoxes(gt_);
      if (!gt.ok()) return Fail(gt.status());
      auto dt = io::ReadBoxes(dt_);
      if (!dt.ok()) return Fail(dt.status());
      data = eval::CocoFromTimedBoxes(*gt, *dt, {tol_us_, camera_});
    } else {
      auto gt = eval::ReadCocoGroundTruth(gt_);
      if (!gt.ok()) return Fail(gt.status());
      data = std::move(*gt);
      const Status st = eval::ReadCocoDetections(dt_, &data);
      if (!st.ok()) return Fail(st);
    }
    auto ev = eval::EvaluateCoco(data, p);
    if (!ev.ok()) return Fail(ev.status());
    if (!coco_data_.empty()) {
      const nlohmann::json params = {{"iou_thrs", p.iou_thrs}, {"max_dets", p.max_dets}, {"use_cats", p.use_cats}};
      const Status st = WriteFileAtomically(coco_data_, eval::CocoDataJson(data, params).dump());
      if (!st.ok()) return Fail(st);
    }
    if (json_) {
      nlohmann::json j = eval::CocoEvaluationJson(*ev, data);
      j["images"] = data.image_ids.size();
      j["gt_boxes"] = data.gt.size();
      j["detections"] = data.dt.size();
      ctx_.out << DumpJson(j, 2) << "\n";
    } else {
      for (const std::string& line : ev->summary_lines) ctx_.out << line << "\n";
    }
    return kExitOk;
  }

 private:
  CLI::App* coco_ = nullptr;
  std::string gt_, dt_, camera_, coco_data_;
  std::string iou_ = "0.5:0.05:0.95";
  std::string max_dets_ = "1,10,100";
  int64_t tol_us_ = 50000;
  bool no_cats_ = false, json_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeEvalCommand(CommandContext ctx) { return std::make_unique<EvalCommand>(ctx); }

}  // namespace saccade::cli
