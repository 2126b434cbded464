// saccade-cli detect INPUT --method dbscan|mreq|fast|falanga: event region
// proposals (paper 001) or the low-latency obstacle detector and its baselines
// (paper 002) over a recording; boxes CSV, per-window latency, and the papers'
// metrics against GT boxes (COCO AP; accuracy NOD/NOR and relative contrast).
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>

#include "engine/core/json_file.h"
#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "engine/core/atomic_file.h"
#include "engine/detect/box_transfer.h"
#include "engine/detect/epcnet.h"
#include "engine/detect/hog_svm.h"
#include "engine/detect/image_detector.h"
#include "engine/detect/obstacle.h"
#include "engine/detect/obstacle_sensors.h"
#include "engine/detect/obstacle_track.h"
#include "engine/detect/proposals.h"
#include "engine/eval/detection_metrics.h"
#include "engine/eval/coco.h"
#include "engine/eval/coco_boxes.h"
#include "engine/eval/coco_json.h"
#include "engine/eval/ttc_metrics.h"
#include "engine/core/rig.h"
#include "engine/session/sequence.h"
#include "engine/session/session_file.h"

namespace saccade::cli {

namespace {

class DetectCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("detect", "Detect moving objects in the events: DBSCAN region proposals (paper 001), "
                                        "the MREQ obstacle detector and its baselines (paper 002)");
    sub_->add_option("INPUT", in_, "Session or event recording")->required();
    sub_->add_option("--method", method_, "dbscan (paper 001), mreq (paper 002), fast or falanga (its baselines)")
        ->check(CLI::IsMember({"dbscan", "mreq", "fast", "falanga"}))
        ->capture_default_str();
    window_opt_ = sub_->add_option("--window-us", window_us_,
                                   "Window, us (dbscan: 33333, the RGB frame period; fast, falanga and mreq --fixed: 10000)");
    sub_->add_option("--step-us", opt_.step_us, "Time between window ends, us (default: the window)");
    sub_->add_option("--from", opt_.from_us, "Start of the range, us (default: the first event)");
    sub_->add_option("--to", opt_.to_us, "End of the range, us (default: the last event)");
    sub_->add_option("--eps", opt_.cluster.dbscan.eps, "DBSCAN radius, px")->capture_default_str();
    sub_->add_option("--min-pts", opt_.cluster.dbscan.min_pts, "DBSCAN minPts (the point itself included)")->capture_default_str();
    sub_->add_option("--min-events", opt_.cluster.min_events, "Events a pixel needs in the window to be active")->capture_default_str();
    sub_->add_option("--min-pixels", opt_.cluster.min_pixels, "Smallest cluster kept, pixels")->capture_default_str();
    sub_->add_option("--split-gap-px", opt_.cluster.split_gap_px,
                     "Cut clusters at sparse columns / rows at least this wide (an XY cut; 0: paper 001's plain DBSCAN)")
        ->capture_default_str();
    sub_->add_flag("--split-keep-whole", opt_.cluster.split_keep_whole,
                   "Keep a cut cluster's whole box too (proposals at two levels)");
    sub_->add_option("--split-fraction", opt_.cluster.split_fraction,
                     "A column / row is sparse below this share of the cluster's mean")
        ->capture_default_str();
    sub_->add_option("--csv", csv_, "Write the boxes: t_us,track_id,class,x,y,w,h,score,camera");
    sub_->add_option("--rgb-depth-m", rgb_depth_m_,
                     "dbscan: also write each box in the RGB camera through the session's rig, on a plane this far away "
                     "(0: at infinity)");
    sub_->add_option("--rgb-pad-px", rgb_pad_px_, "dbscan: padding of the RGB boxes, px (paper 001's crops: 100)")
        ->capture_default_str();
    sub_->add_option("--classifier", classifier_,
                     "dbscan: compare full frame / crops / proposals + classifier on the RGB frames (paper 001's Tables "
                     "5-6) with this detector: hog (OpenCV's people detector), MODEL.json (a HOG-SVM model from train-detector) "
                     "or MODEL.onnx (YOLO-style output)");
    sub_->add_option("--proposal-classifier", proposal_classifier_,
                     "dbscan with --classifier: label the proposals with this HOG-SVM model instead (e.g. one trained "
                     "with loose boxes, while --classifier was trained for sliding windows)");
    sub_->add_option("--onnx-size", onnx_.input_size, "ONNX model input size, px")->capture_default_str();
    sub_->add_option("--labels", labels_, "ONNX class names in index order, comma-separated");
    sub_->add_option("--coco-data", coco_data_, "dbscan with ground truth: write the evaluated boxes (COCO GT and "
                                                "detections in one JSON) for pooling over a dataset");
    sub_->add_option("--compare", compare_, "Write the comparison table (Markdown)");
    sub_->add_option("--gt", gt_, "Ground-truth boxes CSV / NPY (default: the session's)");
    sub_->add_option("--iou", iou_, "IoU thresholds of the AP table besides COCO's 0.50:0.95")->capture_default_str();
    sub_->add_option("--gt-tol-us", gt_tol_us_, "GT boxes are taken at the GT time nearest each window end, within this")
        ->capture_default_str();
    sub_->add_option("--min-visibility", min_visibility_,
                     "GT boxes seen less than this (the simulator's visibility) are crowd regions: not required, "
                     "not false positives (0: every box counts)")
        ->capture_default_str();
    sub_->add_option("--moving-px-s", moving_px_s_, "Evaluate on GT tracks moving at least this fast, px/s (0: all)")
        ->capture_default_str();
    sub_->add_option("--queue-k", obstacle_.queue_k, "mreq: timestamps kept per pixel (K)")->capture_default_str();
    sub_->add_option("--n", obstacle_.window.n, "mreq: events in --dt-s-us that signal an obstacle (N)")->capture_default_str();
    sub_->add_option("--dt-min-us", obstacle_.window.dt_min_us, "mreq: shortest adaptive window")->capture_default_str();
    sub_->add_option("--dt-max-us", obstacle_.window.dt_max_us, "mreq: longest adaptive window")->capture_default_str();
    sub_->add_option("--dt-s-us", obstacle_.window.dt_s_us, "mreq: pre-evaluation window")->capture_default_str();
    sub_->add_flag("--fixed", fixed_, "mreq: fixed windows of --window-us instead of the adaptive ones");
    sub_->add_option("--mean-filter", obstacle_.mean_filter, "mreq, fast: mean filter size (odd)")->capture_default_str();
    sub_->add_option("--opening", obstacle_.opening, "mreq, fast: opening structuring element size")->capture_default_str();
    sub_->add_option("--min-roi-px", obstacle_.min_roi_area_px, "Smallest obstacle box, px^2")->capture_default_str();
    sub_->add_option("--min-contrast", obstacle_.min_contrast,
                     "mreq, fast: no obstacle unless the box's peak stands this far above the rest (0..1; 0 = the paper)")
        ->capture_default_str();
    sub_->add_flag("--no-depth", no_depth_, "mreq, fast: rotation-only compensation even when depth is available");
    sub_->add_flag("--json", json_, "Print a JSON summary");
    AddInputOptions(sub_, &input_);
  }

  // An option the chosen method does not use is an error naming the method, not
  // silently ignored.
  Status CheckOptionsApply() const {
    // The methods that use each group of options.
    struct Use {
      std::vector<std::string> methods;
      std::vector<const char*> options;
    };
    const std::vector<Use> uses = {
        {{"dbscan"},
         {"--step-us", "--eps", "--min-pts", "--min-events", "--min-pixels", "--split-gap-px", "--split-keep-whole",
          "--split-fraction", "--rgb-depth-m", "--rgb-pad-px", "--classifier", "--proposal-classifier", "--onnx-size",
          "--labels", "--compare", "--iou", "--gt-tol-us", "--min-visibility", "--moving-px-s"}},
        {{"mreq"}, {"--queue-k", "--n", "--dt-min-us", "--dt-max-us", "--dt-s-us", "--fixed"}},
        {{"mreq", "fast"}, {"--mean-filter", "--opening", "--min-contrast", "--no-depth"}},
        {{"mreq", "fast", "falanga"}, {"--min-roi-px"}},
    };
    for (const auto& u : uses) {
      if (std::find(u.methods.begin(), u.methods.end(), method_) != u.methods.end()) continue;
      const auto given = std::find_if(u.options.begin(), u.options.end(),
                                      [this](const char* o) { return sub_->get_option(o)->count() > 0; });
      if (given == u.options.end()) continue;
      std::string list;
      for (const auto& m : u.methods) list += (list.empty() ? "" : ", ") + m;
      return Status::InvalidArgument(std::string(*given) + " is not an option of --method " + method_ +
                                     " (it applies to " + list + ")");
    }
    // mreq's adaptive windows: the fixed window and the adaptive parameters exclude each other.
    if (method_ == "mreq" && fixed_)
      for (const char* o : {"--n", "--dt-min-us", "--dt-max-us", "--dt-s-us"})
        if (sub_->get_option(o)->count() > 0)
          return Status::InvalidArgument(std::string(o) + " sets mreq's adaptive windows, which --fixed turns off");
    if (method_ == "mreq" && !fixed_ && window_opt_->count() > 0)
      return Status::InvalidArgument("--window-us applies to mreq with --fixed only (its windows adapt otherwise)");
    return Status::Ok();
  }

  int Run() override {
    if (Status st = CheckOptionsApply(); !st.ok()) return Fail(st);
    auto thresholds = eval::ParseIouThresholds(iou_);
    if (!thresholds.ok()) return Fail(thresholds.status());
    auto rec = OpenInput(in_, input_, ctx_.err);
    if (!rec.ok()) return Fail(rec.status());
    std::string gt_path = gt_;
    if (IsSessionFile(in_)) {
      auto s = ReadSessionFile(in_, input_.open.allow_outside_paths);
      if (!s.ok()) return Fail(s.status());
      if (gt_path.empty() && s->gt.count("boxes")) gt_path = s->resolve(s->gt.at("boxes"));
      session_ = std::move(s).value();
    }
    std::vector<io::Box> gt;
    if (!gt_path.empty()) {
      auto g = io::ReadBoxes(gt_path);
      if (!g.ok()) return Fail(g.status());
      gt = std::move(g).value();
    }
    if (method_ == "dbscan") return RunProposals(**rec, gt, *thresholds);
    return RunObstacles(**rec, gt);
  }

 private:
  int RunProposals(const io::Recording& recording, const std::vector<io::Box>& gt, const std::vector<double>& thresholds) {
    const io::SourceInfo& info = recording.info;
    if (window_opt_->count() > 0) opt_.window_us = window_us_;
    cv::setNumThreads(1);
    TerminalProgress progress(ctx_.err, "detect");
    auto windows = detect::RunProposals(recording.events.span(), info.width, info.height, opt_, progress.progress());
    if (!windows.ok()) return Fail(windows.status());
    std::vector<io::Box> boxes = detect::ProposalBoxes(*windows);
    size_t rgb_boxes = 0;
    if (rgb_depth_m_) {
      if (!session_ || session_->rig.empty()) return Fail(Status::InvalidArgument("--rgb-depth-m needs a session with a rig"));
      if (*rgb_depth_m_ < 0) return Fail(Status::InvalidArgument("--rgb-depth-m must not be negative"));
      auto rig = ReadRigJson(session_->resolve(session_->rig));
      if (!rig.ok()) return Fail(rig.status());
      if (!rig->has_rgb()) return Fail(Status::InvalidArgument(session_->rig + ": the rig has no RGB camera to transfer boxes to"));
      detect::BoxTransfer t;
      t.at_infinity = *rgb_depth_m_ == 0;
      t.depth_m = *rgb_depth_m_;
      t.padding_px = rgb_pad_px_;
      const size_t n = boxes.size();
      for (size_t i = 0; i < n; ++i) {
        const auto r = detect::TransferBox(cv::Rect2d(boxes[i].x, boxes[i].y, boxes[i].w, boxes[i].h), *rig, t);
        if (!r) continue;
        io::Box b = boxes[i];
        b.x = r->x, b.y = r->y, b.w = r->width, b.h = r->height;
        b.camera = "rgb";
        boxes.push_back(b);
        ++rgb_boxes;
      }
    }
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
                        {"boxes", boxes.size() - rgb_boxes},
                        {"rgb_boxes", rgb_boxes},
                        {"window_us", opt_.window_us},
                        {"runtime_ms", {{"min", rt.min_ms}, {"mean", rt.mean_ms}, {"max", rt.max_ms}, {"total", rt.total_ms}}}};
    std::vector<std::pair<std::string, double>> table;
    if (!gt.empty()) {
      const std::vector<io::Box> used = moving_px_s_ > 0 ? eval::MovingBoxes(gt, moving_px_s_) : gt;
      const eval::CocoData data = eval::CocoFromFrames(ends, used, boxes, {gt_tol_us_, "event", /*class_agnostic=*/true, min_visibility_});
      eval::CocoParams coco;
      auto ev = eval::EvaluateCoco(data, coco);
      if (!ev.ok()) return Fail(ev.status());
      eval::CocoParams low;
      low.iou_thrs = thresholds;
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
      if (!coco_data_.empty()) {
        const Status st = WriteFileAtomically(coco_data_, eval::CocoDataJson(data, {{"iou_thrs", thresholds}}).dump());
        if (!st.ok()) return Fail(st);
      }
    }
    if (!classifier_.empty()) {
      const Status st = Compare(*windows, gt, thresholds, &j);
      if (!st.ok()) return Fail(st);
    }
    if (json_) {
      ctx_.out << DumpJson(j, 2) << "\n";
      return kExitOk;
    }
    if (j.contains("compare_markdown")) ctx_.out << j["compare_markdown"].get<std::string>();
    char line[200];
    std::snprintf(line, sizeof line, "%zu windows of %lld us, %zu boxes; clustering %.3f ms per window (min %.3f, max %.3f)\n",
                  windows->size(), static_cast<long long>(opt_.window_us), boxes.size() - rgb_boxes, rt.mean_ms, rt.min_ms, rt.max_ms);
    ctx_.out << line;
    if (!csv_.empty()) ctx_.out << "wrote " << csv_ << "\n";
    for (const auto& [k, v] : table) {
      std::snprintf(line, sizeof line, "  %-16s %.3f\n", k.c_str(), v);
      ctx_.out << line;
    }
    return kExitOk;
  }

  int RunObstacles(const io::Recording& recording, const std::vector<io::Box>& gt);
  // Paper 001's FF / Crop / EPCNet table on the session's RGB frames.
  Status Compare(const std::vector<detect::WindowProposals>& windows, const std::vector<io::Box>& gt,
                 const std::vector<double>& thresholds, nlohmann::json* j);

  std::string in_, method_ = "dbscan", csv_, gt_, iou_ = "0.1,0.25,0.4,0.5,0.75";
  CLI::Option* window_opt_ = nullptr;
  int64_t window_us_ = 33333;
  detect::ProposalOptions opt_;
  detect::ObstacleParams obstacle_;
  std::optional<double> rgb_depth_m_;
  double rgb_pad_px_ = 0;
  std::string classifier_, proposal_classifier_, labels_, compare_, coco_data_;
  detect::OnnxDetectorOptions onnx_;
  bool fixed_ = false, no_depth_ = false;
  std::optional<SessionFile> session_;
  int64_t gt_tol_us_ = 1000;
  double moving_px_s_ = 2.0;
  double min_visibility_ = 0.5;
  bool json_ = false;
  InputArgs input_;
};

Status DetectCommand::Compare(const std::vector<detect::WindowProposals>& windows, const std::vector<io::Box>& gt,
                              const std::vector<double>& thresholds, nlohmann::json* j) {
  if (!session_ || session_->rig.empty() || session_->source("frames").empty())
    return Status::InvalidArgument("--classifier needs a session with RGB frames and a rig");
  if (gt.empty()) return Status::InvalidArgument("--classifier needs GT boxes to score the comparison");
  auto rig = ReadRigJson(session_->resolve(session_->rig));
  if (!rig.ok()) return rig.status();
  if (!rig->has_rgb()) return Status::InvalidArgument(session_->rig + ": the rig has no RGB camera");
  auto frames = io::OpenFrames(session_->source("frames"));
  if (!frames.ok()) return frames.status();
  std::unique_ptr<detect::ImageDetector> det;
  const auto ends_with = [&](const std::string& e) {
    return classifier_.size() >= e.size() && classifier_.compare(classifier_.size() - e.size(), e.size(), e) == 0;
  };
  if (classifier_ == "hog") {
    det = detect::MakeHogPeopleDetector();
  } else if (!ends_with(".onnx")) {  // a HOG-SVM model (JSON)
    auto m = detect::LoadHogSvm(classifier_);
    if (!m.ok()) return m.status();
    det = detect::MakeHogSvmDetector(std::move(m).value());
  } else {
    std::stringstream ss(labels_);
    for (std::string l; std::getline(ss, l, ',');) onnx_.labels.push_back(l);
    auto d = detect::MakeOnnxDetector(classifier_, onnx_);
    if (!d.ok()) return d.status();
    det = std::move(d).value();
  }
  detect::EpcnetOptions eo;
  eo.transfer.at_infinity = rgb_depth_m_ && *rgb_depth_m_ == 0;
  eo.transfer.depth_m = rgb_depth_m_ && *rgb_depth_m_ > 0 ? *rgb_depth_m_ : 10.0;
  eo.crop_padding_px = rgb_pad_px_ > 0 ? rgb_pad_px_ : 100.0;
  eo.frames_shift_us = FramesShiftUs(&*session_, &*rig);
  TerminalProgress progress(ctx_.err, "detect");
  std::unique_ptr<detect::ImageDetector> proposal_det;
  if (!proposal_classifier_.empty()) {
    auto m = detect::LoadHogSvm(proposal_classifier_);
    if (!m.ok()) return m.status();
    proposal_det = detect::MakeHogSvmDetector(std::move(m).value());
  }
  auto r = detect::RunEpcnet(windows, **frames, *rig, *det, eo, progress.progress(), proposal_det.get());
  if (!r.ok()) return r.status();
  // Per variant and GT class: AP at each threshold and COCO AP, against the RGB GT at the frames.
  // Static tracks (parked cars) are crowd regions here: the RGB detectors see them.
  const std::vector<io::Box> used = moving_px_s_ > 0 ? eval::StaticBoxesAsCrowd(gt, moving_px_s_) : gt;
  const double min_visibility = moving_px_s_ > 0 ? std::max(min_visibility_, 1e-9) : min_visibility_;
  std::string md = "| variant | class | ";
  for (double t : thresholds) md += "AP@" + std::to_string(t).substr(0, 4) + " | ";
  md += "COCO AP | ms per frame |\n|---|---|" + std::string(thresholds.size() * 4, '-') + "---|---|\n";
  for (size_t i = 0; i < thresholds.size(); ++i) md.replace(md.find("----"), 4, "---|");
  nlohmann::json rows = nlohmann::json::array();
  const std::pair<const char*, const std::vector<io::Box>*> variants[] = {
      {"FF", &r->full_frame}, {"Crop", &r->crop}, {"EPCNet", &r->epcnet}};
  for (const auto& [name, boxes] : variants) {
    const eval::CocoData data = eval::CocoFromFrames(r->frame_t_us, used, *boxes, {gt_tol_us_, "rgb", false, min_visibility});
    eval::CocoParams low;
    low.iou_thrs = thresholds;
    auto ev_low = eval::EvaluateCoco(data, low);
    auto ev = eval::EvaluateCoco(data);
    if (!ev_low.ok()) return ev_low.status();
    if (!ev.ok()) return ev.status();
    const std::string variant = name;
    const std::vector<double>& ms = variant == "FF" ? r->full_frame_ms : variant == "Crop" ? r->crop_ms : r->epcnet_ms;
    const double mean_ms = eval::RuntimeStatsOf(ms).mean_ms;
    for (size_t k = 0; k < ev->K; ++k) {
      nlohmann::json row = {{"variant", name}, {"class", data.category_names[k]}, {"AP", ev->ApOfCategory(k)},
                            {"ms_per_frame", mean_ms}};
      char cell[32];
      md += std::string("| ") + name + " | " + data.category_names[k] + " | ";
      for (size_t t = 0; t < ev_low->T; ++t) {
        const double ap = ev_low->ApOfCategoryAtIou(k, t);
        row["AP@" + std::to_string(thresholds[t]).substr(0, 4)] = ap;
        std::snprintf(cell, sizeof cell, "%.3f | ", ap);
        md += cell;
      }
      std::snprintf(cell, sizeof cell, "%.3f | %.1f |\n", ev->ApOfCategory(k), mean_ms);
      md += cell;
      rows.push_back(row);
    }
  }
  (*j)["compare"] = rows;
  (*j)["compare_detections"] = {{"FF", r->full_frame.size()}, {"Crop", r->crop.size()}, {"EPCNet", r->epcnet.size()}};
  (*j)["compare_markdown"] = md;
  (*j)["classifier"] = det->name();
  if (proposal_det) (*j)["proposal_classifier"] = proposal_classifier_;
  (*j)["frames"] = r->frame_t_us.size();
  if (!compare_.empty()) SACCADE_RETURN_IF_ERROR(WriteFileAtomically(compare_, md));
  return Status::Ok();
}

int DetectCommand::RunObstacles(const io::Recording& recording, const std::vector<io::Box>& gt) {
  auto method = detect::ParseObstacleMethod(method_);
  if (!method.ok()) return Fail(method.status());
  obstacle_.method = *method;
  obstacle_.adaptive = !fixed_;
  obstacle_.fixed_window_us = window_opt_->count() > 0 ? window_us_ : 10000;

  // The sensors beside the events, from the session: IMU (rotation),
  // odometry (velocity), depth and rig (translation).
  std::optional<Rig> rig;
  if (session_ && !session_->rig.empty()) {
    auto r = ReadRigJson(session_->resolve(session_->rig));
    if (!r.ok()) return Fail(r.status());
    rig = std::move(r).value();
  }
  auto sensors = detect::LoadObstacleSensors(recording, session_ ? &*session_ : nullptr, rig ? &*rig : nullptr, !no_depth_);
  if (!sensors.ok()) return Fail(sensors.status());
  if (!sensors->camera_from_rig && !sensors->imu.empty() && obstacle_.method != detect::ObstacleMethod::kFalanga)
    ctx_.err << "saccade-cli detect: no rig: rotation compensation assumes a 90-degree field of view\n";
  const CameraModel& camera = sensors->camera;
  const std::vector<io::OdometrySample>& odom = sensors->odometry;
  detect::EventFrameDepth* depth = sensors->depth.get();

  cv::setNumThreads(1);  // per-window runtimes are single-core figures, as the paper's
  detect::ObstacleInputs in = sensors->Inputs(recording.events.span());
  in.from_us = opt_.from_us, in.to_us = opt_.to_us;
  in.keep_images = !gt.empty();
  TerminalProgress progress(ctx_.err, "detect");
  auto windows = detect::RunObstacleDetector(in, obstacle_, progress.progress());
  if (!windows.ok()) return Fail(windows.status());

  // Detections to tracks: depth over the box, 3-D position in the odometry's
  // world, Kalman velocity, and the repulsive command (paper 002 Section 4).
  detect::ObstacleTracker tracker(camera, odom.empty() ? nullptr : &odom);
  std::vector<detect::TrackedObstacle> tracked;
  std::vector<io::Box> boxes;
  std::vector<double> ms, comp_ms, image_ms, filter_ms, detect_ms;
  for (const auto& w : *windows) {
    if (!w.ran) continue;
    ms.push_back(w.total_ms), comp_ms.push_back(w.compensation_ms), image_ms.push_back(w.image_ms);
    filter_ms.push_back(w.filter_ms), detect_ms.push_back(w.detect_ms);
    if (!w.box) continue;
    io::Box b;
    b.t_us = w.t1_us;
    b.label = "obstacle";
    b.x = w.box->x, b.y = w.box->y, b.w = w.box->width, b.h = w.box->height;
    b.camera = "event";
    if (depth) {
      auto d = depth->at(w.t1_us);
      if (!d.ok()) return Fail(d.status());
      if (auto o = tracker.Add(w.t1_us, *w.box, *d)) {
        b.track_id = o->track_id;
        tracked.push_back(*o);
      }
    }
    boxes.push_back(b);
  }
  if (!csv_.empty()) {
    const Status st = io::WriteBoxesCsv(csv_, boxes);
    if (!st.ok()) return Fail(st);
  }
  auto stats = [](const std::vector<double>& v) {
    const eval::RuntimeStats r = eval::RuntimeStatsOf(v);
    return nlohmann::json{{"min", r.min_ms}, {"mean", r.mean_ms}, {"max", r.max_ms}, {"total", r.total_ms}};
  };
  nlohmann::json j = {{"method", method_},
                      {"windows", windows->size()},
                      {"runs", ms.size()},
                      {"boxes", boxes.size()},
                      {"translation", depth != nullptr && !odom.empty() && obstacle_.method != detect::ObstacleMethod::kFalanga},
                      {"runtime_ms", stats(ms)},
                      {"stages_ms",
                       {{"compensation", stats(comp_ms)}, {"image", stats(image_ms)}, {"filters", stats(filter_ms)}, {"detect", stats(detect_ms)}}}};
  std::vector<int64_t> lengths;
  for (const auto& w : *windows) lengths.push_back(w.t1_us - w.t0_us);
  if (!lengths.empty()) {
    j["window_us"] = {{"min", *std::min_element(lengths.begin(), lengths.end())},
                      {"max", *std::max_element(lengths.begin(), lengths.end())}};
  }
  if (!tracked.empty()) {
    nlohmann::json tracks = nlohmann::json::array();
    for (size_t i = 0; i < tracked.size(); ++i) {
      const detect::TrackedObstacle& o = tracked[i];
      if (i + 1 < tracked.size() && tracked[i + 1].track_id == o.track_id) continue;  // the last state of each track
      size_t n = 0;
      for (const auto& x : tracked) n += x.track_id == o.track_id;
      tracks.push_back({{"track_id", o.track_id}, {"detections", n}, {"t_us", o.t_us}, {"depth_m", o.depth_m},
                        {"position_m", {o.position_world.x(), o.position_world.y(), o.position_world.z()}},
                        {"velocity_m_s", {o.velocity_world.x(), o.velocity_world.y(), o.velocity_world.z()}},
                        {"command", {o.command.x(), o.command.y(), o.command.z()}}});
    }
    j["tracks"] = tracks;
  }
  if (!gt.empty()) {
    const eval::ObstacleScore sc = eval::ScoreObstacleWindows(*windows, gt);
    j["eval"] = {{"with_obstacle", sc.with_obstacle}, {"NOR", sc.nor}, {"NOD", sc.nod}, {"accuracy", sc.accuracy},
                 {"false_alarms", sc.false_alarms}, {"mean_iou", sc.mean_iou},
                 {"chi", {{"windows", sc.chi_count}, {"min", sc.chi_min}, {"mean", sc.chi_mean}, {"max", sc.chi_max}}}};
  }
  if (json_) {
    ctx_.out << DumpJson(j, 2) << "\n";
    return kExitOk;
  }
  const eval::RuntimeStats rt = eval::RuntimeStatsOf(ms);
  char line[240];
  std::snprintf(line, sizeof line, "%s: %zu windows (%zu run), %zu detections; %.3f ms per window (min %.3f, max %.3f, total %.1f)\n",
                method_.c_str(), windows->size(), ms.size(), boxes.size(), rt.mean_ms, rt.min_ms, rt.max_ms, rt.total_ms);
  ctx_.out << line;
  if (j.contains("eval")) {
    const auto& e = j["eval"];
    std::snprintf(line, sizeof line, "  accuracy NOD/NOR %zu/%zu = %.3f; relative contrast chi mean %.3f (min %.3f, max %.3f); %zu false alarms\n",
                  e["NOD"].get<size_t>(), e["NOR"].get<size_t>(), e["accuracy"].get<double>(), e["chi"]["mean"].get<double>(),
                  e["chi"]["min"].get<double>(), e["chi"]["max"].get<double>(), e["false_alarms"].get<size_t>());
    ctx_.out << line;
  }
  if (!csv_.empty()) ctx_.out << "wrote " << csv_ << "\n";
  return kExitOk;
}

}  // namespace

std::unique_ptr<Command> MakeDetectCommand(CommandContext ctx) { return std::make_unique<DetectCommand>(ctx); }

}  // namespace saccade::cli
