// saccade-cli ttc INPUT: time to collision of the boxed target over a range of the
// sequence (or once over it with --single), by paper 000's method or a baseline;
// CSV of the estimates, and a JSON summary with e_TTC against ground truth.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>

#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "engine/eval/ttc_metrics.h"
#include "engine/io/ttc_series.h"
#include "engine/core/rig.h"
#include "engine/session/session_file.h"
#include "engine/ttc/ablation.h"
#include "engine/ttc/ttc_batches.h"
#include "engine/ttc/ttc_runner.h"

namespace saccade::cli {

namespace {

// A figure that could not be computed is null, never a stand-in number.
nlohmann::json JsonNumber(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The estimate's own fields: ttc_s, divergence and a are null unless it is valid
// (ttc_s also for a valid estimate without expansion), with the reason otherwise.
void PutEstimate(const ttc::TtcEstimate& e, nlohmann::json* j) {
  const bool ttc = e.valid && e.a.z() > 0 && std::isfinite(e.ttc_s);
  (*j)["valid"] = e.valid;
  (*j)["ttc_s"] = ttc ? nlohmann::json(e.ttc_s) : nlohmann::json(nullptr);
  (*j)["divergence"] = e.valid ? nlohmann::json(e.a.z()) : nlohmann::json(nullptr);
  (*j)["a_z"] = (*j)["divergence"];
  if (!e.valid) (*j)["a"] = nullptr;
  else if (e.has_foe) (*j)["a"] = {e.a.x(), e.a.y(), e.a.z()};
  else (*j)["a"] = {nullptr, nullptr, e.a.z()};  // the divergence alone: no focus of expansion estimated
  if (!e.valid) (*j)["reason"] = e.reason;
  else if (!ttc) (*j)["ttc_reason"] = "divergence <= 0: no expansion, so no collision ahead";
  if (!e.init.empty()) (*j)["init"] = e.init;
  if (!e.normal_flow.empty()) (*j)["normal_flow"] = e.normal_flow;
  if (!e.registration.empty()) (*j)["registration"] = e.registration;
  if (!std::isnan(e.scale)) (*j)["scale"] = e.scale;
  (*j)["n_events"] = e.n_events;
  (*j)["runtime_ms"] = e.runtime_ms;
}

nlohmann::json RectJson(const ttc::Rect& r) { return {r.x0, r.y0, r.x1, r.y1}; }

Result<CameraModel> ReadCamera(const std::string& path) {
  auto rig = ReadRigJson(path);
  if (rig.ok()) return rig->event_camera;
  std::ifstream f(path);
  if (!f) return Status::NotFound("cannot open camera file " + path);
  nlohmann::json j;
  try {
    f >> j;
  } catch (const std::exception& e) {
    return Status::InvalidArgument(path + ": not JSON: " + e.what());
  }
  auto cam = CameraModelFromJson(j.contains("event_camera") ? j["event_camera"] : j);
  if (!cam.ok()) return Status::InvalidArgument(path + ": " + cam.status().message());
  return cam;
}

class TtcCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("ttc", "Time to collision of a boxed target (paper 000's method and baselines)");
    sub_->add_option("INPUT", in_, "Session or event recording")->required();
    auto* box = sub_->add_option("--box", box_, "Fixed target box in event-camera pixels: x0,y0,x1,y1");
    sub_->add_option("--boxes", boxes_, "Boxes CSV / NPY of the target (default: the session's ground truth)")->excludes(box);
    sub_->add_option("--track", track_, "Track id of the target in the boxes (default: the longest track)");
    sub_->add_option("--camera", camera_, "Event camera model (camera or rig JSON; default: the session's rig, "
                                          "else pixels with the principal point at the image centre)");
    sub_->add_option("--method", method_, "ettc, ettc-cmax, cmax-affine, cmax-tv-affine, scaling, rgb-foe, or all (a comparison table)")
        ->check([](const std::string& m) {
          return m == "all" || ttc::ParseTtcMethod(m) ? std::string()
                                                      : "'" + m + "' is not ettc, ettc-cmax, cmax-affine, cmax-tv-affine, scaling, rgb-foe or all";
        })
        ->capture_default_str();
    auto* n = sub_->add_option("--events-per-estimate", opt_.events_per_estimate, "Windows of this many box events");
    auto* g = sub_->add_option("--growth", opt_.growth, "Windows over which the box grew by this fraction (e.g. 0.1)")->excludes(n);
    auto* gp = sub_->add_option("--growth-px", opt_.growth_px, "Windows over which the box grew by this many pixels (paper 000: 40)")
                   ->excludes(n)->excludes(g);
    sub_->add_option("--window-us", window_us_, "Windows of this duration, us (default: windows over which the box grew by 40 px)")->excludes(n)->excludes(g)->excludes(gp);
    sub_->add_option("--max-events", opt_.max_events, "Thin windows to at most this many events (0: all)")->capture_default_str();
    sub_->add_option("--max-window-us", opt_.max_window_us, "Longest event-count window, us")->capture_default_str();
    sub_->add_option("--step-us", opt_.step_us, "Time between estimates, us")->capture_default_str();
    auto* single = sub_->add_flag("--single", single_, "One estimate over all events of the range (without --box or --boxes: "
                                                      "the whole sensor is the target)");
    sub_->add_option("--batches-us", batch_us_, "One estimate per consecutive batch of this many us (divergence "
                                                "benchmarks' protocol; without a box: the whole sensor), scored "
                                                "against the ground-truth divergence")
        ->excludes(single)
        ->check(CLI::PositiveNumber);
    sub_->add_option("--gt-divergence", gt_div_, "Ground-truth divergence CSV (t0_us,t1_us,divergence_per_s; default: "
                                                  "the session's, else 1 / the ground-truth TTC)");
    sub_->add_option("--from", from_us_, "Start of the range, us (default: the first event)");
    sub_->add_option("--to", to_us_, "End of the range, us (default: the last event)");
    sub_->add_option("--gt", gt_, "Ground-truth TTC CSV (t_us,ttc_s; default: the session's)");
    sub_->add_option("--frames", frames_, "RGB frames for rgb-foe (default: the session's)");
    sub_->add_option("--csv", csv_, "Write the estimates: " + ttc::TtcCsvHeader());
    sub_->add_flag("--json", json_, "Print a JSON summary");
    sub_->add_option("--table", table_, "Write the method table (CSV, or Markdown for .md)");
    sub_->add_flag("--grid", opt_.cmax_grid, "CMax methods: start from the best point of a coarse divergence grid");
    sub_->add_option("--shrink", opt_.box_shrink, "Remove this fraction of the box on each side")->capture_default_str();
    sub_->add_option("--inner", opt_.inner_fraction, "Drop events inside the box shrunk by this fraction (annulus)");
    sub_->add_option("--ttc-min", opt_.ttc_min_s, "Gate: shortest accepted TTC, s")->capture_default_str();
    sub_->add_option("--ttc-max", opt_.ttc_max_s, "Gate: longest accepted TTC, s")->capture_default_str();
    sub_->add_option("--objective", objective_, "CMax objective: variance, mean-square or gradient-magnitude")
        ->capture_default_str();
    sub_->add_flag("--normalized", opt_.cmax.contrast.normalized, "CMax: the normalised objective");
    sub_->add_option("--cmax-iterations", opt_.cmax.max_iterations,
                     "CMax: solver iterations; a solve that has not converged by then is no estimate")
        ->check(CLI::Range(1, 10000))
        ->capture_default_str();
    sub_->add_option("--flow", flow_, "ettc normal flow: plane (plane fits to the events: in a time band, or by consensus where several edges cross the same pixels), band or consensus (always that fit), or lts (the smoothed LTS gradient, faster)")
        ->capture_default_str();
    sub_->add_option("--flow-radius", opt_.ettc.flow.radius_px,
                     "ettc plane fits: window radius, px (the window is 2r+1 square; paper 000's code: 4)")
        ->capture_default_str()
        ->check(CLI::Range(1, 16));
    sub_->add_option("--lts-bilateral", opt_.ettc.lts.bilateral_diameter,
                     "ettc LTS smoothing: bilateral filter diameter, px (0: median and Gaussian only)")
        ->capture_default_str()
        ->check(CLI::Range(0, 15));
    sub_->add_option("--flow-band-px", opt_.ettc.flow.band_px,
                     "ettc plane fits: events within the time the edge needs to cross this many pixels")
        ->capture_default_str();
    sub_->add_flag("--no-registration", no_registration_, "ettc: the linear estimate alone, without the LTS registration");
    sub_->add_flag("--no-scale-search", no_scale_search_,
                   "ettc: keep the normal flows' magnitude (default: where the median normal flow moves under 12 px "
                   "over the window, the scale of the estimate in [0.5, 1.3] that warps the events sharpest)");
    sub_->add_option("--consensus-px", opt_.ettc.consensus.inlier_px,
                     "ettc --flow consensus: an event lies on a plane within this many pixels of its edge")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    sub_->add_option("--consensus-min", opt_.ettc.consensus.min_inliers,
                     "ettc --flow consensus: fewest events on the plane")
        ->capture_default_str()
        ->check(CLI::Range(3, 1000));
    sub_->add_option("--lts-sigma-time", opt_.ettc.lts.bilateral_sigma_time_s, "ettc LTS bilateral filter: range sigma, s")
        ->capture_default_str();
    AddInputOptions(sub_, &input_);
  }

  int Run() override {
    std::vector<ttc::TtcMethod> methods;
    if (method_ == "all") {
      methods = ttc::AllTtcMethods();
      if (!csv_.empty()) return Fail(Status::InvalidArgument("--csv takes one method, not --method all (use --table)"));
    } else {
      const auto method = ttc::ParseTtcMethod(method_);
      if (!method) return Fail(Status::InvalidArgument("--method '" + method_ + "' is not one of ettc, ettc-cmax, "
                                                       "cmax-affine, cmax-tv-affine, scaling, rgb-foe, all"));
      methods = {*method};
    }
    const bool want_rgb = std::find(methods.begin(), methods.end(), ttc::TtcMethod::kRgb) != methods.end();
    const auto objective = motion::ParseObjective(objective_);
    if (!objective) return Fail(Status::InvalidArgument("--objective '" + objective_ + "' is not variance, mean-square or gradient-magnitude"));
    opt_.cmax.contrast.objective = *objective;
    if (flow_ != "plane" && flow_ != "band" && flow_ != "lts" && flow_ != "consensus")
      return Fail(Status::InvalidArgument("--flow '" + flow_ + "' is not plane, band, consensus or lts"));
    opt_.ettc.flow_source = flow_ == "lts"         ? ttc::FlowSource::kLtsGradient
                            : flow_ == "consensus" ? ttc::FlowSource::kConsensus
                            : flow_ == "band"      ? ttc::FlowSource::kBand
                                                   : ttc::FlowSource::kPlaneFit;
    if (window_us_) {
      opt_.window_us = *window_us_;
    } else if (opt_.events_per_estimate == 0 && opt_.growth <= 0 && opt_.growth_px <= 0) {
      opt_.growth_px = 40;  // paper 000's adaptive windows
    }
    if (opt_.window_us <= 0 || opt_.step_us <= 0 || opt_.max_window_us <= 0)
      return Fail(Status::InvalidArgument("--window-us, --step-us and --max-window-us must be positive"));
    if (opt_.box_shrink < 0 || opt_.box_shrink >= 0.5 || opt_.inner_fraction < 0 || opt_.inner_fraction >= 0.5)
      return Fail(Status::InvalidArgument("--shrink and --inner must be in [0, 0.5)"));
    if (no_registration_) opt_.ettc.refine = false;
    if (no_scale_search_) opt_.ettc.scale_search.iterations = 0;
    cv::setNumThreads(1);  // per-estimate runtimes are single-core figures

    auto rec = OpenInput(in_, input_, ctx_.err);
    if (!rec.ok()) return Fail(rec.status());
    const io::SourceInfo& info = (*rec)->info;
    std::string boxes_path = boxes_, gt_path = gt_, frames_path = frames_, rig_path;
    if (IsSessionFile(in_)) {
      auto s = ReadSessionFile(in_, input_.open.allow_outside_paths);
      if (!s.ok()) return Fail(s.status());
      if (boxes_path.empty() && !box_ && s->gt.count("boxes")) boxes_path = s->resolve(s->gt.at("boxes"));
      if (gt_path.empty() && s->gt.count("ttc")) gt_path = s->resolve(s->gt.at("ttc"));
      if (gt_div_.empty() && s->gt.count("divergence")) gt_div_ = s->resolve(s->gt.at("divergence"));
      if (frames_path.empty()) frames_path = s->source("frames");
      if (!s->rig.empty()) rig_path = s->resolve(s->rig);
    }

    ttc::TtcInputs in;
    in.events = (*rec)->events.span();
    if (!camera_.empty() || !rig_path.empty()) {
      auto cam = ReadCamera(camera_.empty() ? rig_path : camera_);
      if (!cam.ok()) return Fail(cam.status());
      if (cam->width() != info.width || cam->height() != info.height)
        return Fail(Status::InvalidArgument("the camera is " + std::to_string(cam->width()) + "x" + std::to_string(cam->height()) +
                                            " but the events are " + std::to_string(info.width) + "x" + std::to_string(info.height)));
      in.undistorter = motion::Undistorter(*cam);
    } else {
      in.undistorter = motion::Undistorter(info.width, info.height, motion::PixelFrame::ImageCentre(info.width, info.height));
    }
    std::vector<io::Box> boxes;
    const bool whole_sensor = !box_ && boxes_.empty() && (batch_us_ || (single_ && boxes_path.empty()));
    std::optional<ttc::Rect> fixed_box;
    if (box_) {
      auto r = ttc::ParseRect(*box_);
      if (!r.ok()) return Fail(r.status());
      fixed_box = *r;
    } else if (whole_sensor) {
      fixed_box = ttc::Rect{0, 0, static_cast<double>(info.width), static_cast<double>(info.height)};
    }
    if (fixed_box) {
      in.track = ttc::BoxTrack::Fixed(*fixed_box);
    } else {
      if (boxes_path.empty())
        return Fail(Status::InvalidArgument("no target: give --box or --boxes (the input has no ground-truth boxes), "
                                            "or --single / --batches-us for the whole sensor"));
      auto b = io::ReadBoxes(boxes_path);
      if (!b.ok()) return Fail(b.status());
      boxes = std::move(b).value();
      auto t = ttc::BoxTrack::FromBoxes(boxes, "event", track_);
      if (!t.ok()) return Fail(Status::InvalidArgument(boxes_path + ": " + t.status().message()));
      in.track = std::move(t).value();
    }
    std::unique_ptr<io::FrameSource> frames;
    if (want_rgb && method_ == "all" && (frames_path.empty() || boxes.empty())) {
      methods.pop_back();  // rgb-foe is last: without frames and RGB boxes the table leaves it out
    } else if (want_rgb) {
      if (frames_path.empty()) return Fail(Status::InvalidArgument("rgb-foe needs RGB frames (--frames)"));
      auto f = io::OpenFrames(frames_path);
      if (!f.ok()) return Fail(f.status());
      frames = std::move(f).value();
      in.frames = frames.get();
      if (boxes.empty()) return Fail(Status::InvalidArgument("rgb-foe needs boxes in the RGB camera (--boxes)"));
      auto t = ttc::BoxTrack::FromBoxes(boxes, "rgb", in.track.track_id());
      if (!t.ok()) return Fail(Status::InvalidArgument(boxes_path + ": " + t.status().message()));
      in.rgb_track = std::move(t).value();
    }
    io::TtcSeries gt;
    if (!gt_path.empty()) {
      auto g = io::ReadTtcCsv(gt_path);
      if (!g.ok()) return Fail(g.status());
      gt = std::move(g).value();
    }
    // Batches start on a multiple of their length (a generated sequence's at 0), unless --from says otherwise.
    const int64_t from = from_us_ ? *from_us_
                                  : batch_us_ ? info.t_first_us - ((info.t_first_us % *batch_us_) + *batch_us_) % *batch_us_
                                              : info.t_first_us;
    const int64_t to = to_us_ ? *to_us_ : info.t_last_us + 1;
    if (to <= from) return Fail(Status::InvalidArgument("--to must be after --from"));

    const int64_t track_id = in.track.track_id();
    if (batch_us_) return RunBatches(methods, in, from, to, fixed_box, gt);
    std::vector<ttc::AblationRow> rows;
    nlohmann::json all = nlohmann::json::array();
    for (ttc::TtcMethod m : methods) {
      ttc::TtcRunOptions o = opt_;
      o.method = m;
      ttc::TtcRunner runner(in, o);
      std::vector<ttc::TtcEstimate> estimates;
      if (single_) {
        auto e = runner.Single(from, to);
        if (!e.ok()) return Fail(e.status());
        estimates.push_back(*e);
        estimates_of_single_ = *e;
      } else {
        const TerminalProgress line(ctx_.err, std::string("ttc ") + ttc::TtcMethodName(m));
        auto r = runner.Run(from, to, line.progress());
        if (!r.ok()) return Fail(r.status());
        estimates = std::move(r).value();
      }
      if (!csv_.empty()) {
        std::ofstream f(csv_);
        f << ttc::TtcCsvHeader() << "\n";
        for (const auto& e : estimates) f << ttc::TtcCsvRow(e) << "\n";
        if (!f) return Fail(Status::IoError("cannot write " + csv_));
      }
      const ttc::AblationRow row = ttc::Summarize(ttc::TtcMethodName(m), estimates, gt);
      rows.push_back(row);
      nlohmann::json j;
      j["method"] = row.method;
      j["estimates"] = row.estimates;
      j["valid"] = row.valid;
      if (track_id >= 0) j["track"] = track_id;
      if (fixed_box) j["box"] = RectJson(*fixed_box);
      j["median_runtime_ms"] = row.runtime.median_ms;
      j["runtime_ms"] = {{"min", row.runtime.min_ms}, {"mean", row.runtime.mean_ms}, {"max", row.runtime.max_ms},
                         {"total", row.runtime.total_ms}};
      if (!gt.t_us.empty()) {
        j["e_ttc_percent"] = JsonNumber(row.error.mean_percent);
        j["median_error_percent"] = JsonNumber(row.error.median_percent);
        j["p90_error_percent"] = JsonNumber(row.error.p90_percent);
        j["compared"] = row.error.compared;
        j["unestimated"] = row.error.unestimated;  // left out: no finite TTC estimate
        j["no_ground_truth"] = row.error.no_ground_truth;  // left out: no finite ground truth at its time
      }
      if (single_) {
        const auto& e = estimates.front();
        PutEstimate(e, &j);
        j["t_us"] = e.t_us;
      } else if (!row.reasons.empty()) {
        j["invalid_reasons"] = nlohmann::json::array();
        for (const auto& [why, n] : row.reasons) j["invalid_reasons"].push_back({{"reason", why}, {"count", n}});
      }
      all.push_back(j);
    }
    if (!table_.empty()) {
      std::ofstream f(table_);
      const bool md = table_.size() > 3 && table_.substr(table_.size() - 3) == ".md";
      f << (md ? ttc::AblationMarkdown(rows) : ttc::AblationCsv(rows));
      if (!f) return Fail(Status::IoError("cannot write " + table_));
    }
    if (json_) {
      ctx_.out << (methods.size() == 1 ? all[0] : nlohmann::json{{"methods", all}}).dump(2) << "\n";
    } else if (methods.size() > 1) {
      ctx_.out << ttc::AblationMarkdown(rows);
    } else {
      const auto& r = rows.front();
      ctx_.out << r.method << ": " << r.estimates << " estimates (" << r.valid << " valid), median runtime "
               << r.runtime.median_ms << " ms";
      if (!gt.t_us.empty()) ctx_.out << ", e_TTC " << r.error.mean_percent << " %";
      if (single_) {
        const auto& e = estimates_of_single_;
        if (!e.valid) ctx_.out << ", no estimate: " << e.reason;
        else if (e.a.z() > 0) ctx_.out << ", TTC " << e.ttc_s << " s (divergence " << e.a.z() << " /s)";
        else ctx_.out << ", divergence " << e.a.z() << " /s: no expansion, no TTC";
      }
      ctx_.out << "\n";
    }
    return kExitOk;
  }

 private:
  // Per consecutive batch: estimates, ground truth and the error; JSON, CSV or a table.
  int RunBatches(const std::vector<ttc::TtcMethod>& methods, const ttc::TtcInputs& in, int64_t from, int64_t to,
                 const std::optional<ttc::Rect>& box, const io::TtcSeries& gt_ttc);

  std::string in_, method_ = "ettc", boxes_, camera_, gt_, gt_div_, frames_, csv_, table_, objective_ = "variance",
      flow_ = "plane";
  std::optional<std::string> box_;
  std::optional<int64_t> batch_us_;
  ttc::TtcEstimate estimates_of_single_;
  int64_t track_ = -1;
  std::optional<int64_t> window_us_, from_us_, to_us_;
  bool single_ = false, json_ = false, no_registration_ = false, no_scale_search_ = false;
  ttc::TtcRunOptions opt_;
  InputArgs input_;
};

int TtcCommand::RunBatches(const std::vector<ttc::TtcMethod>& methods, const ttc::TtcInputs& in, int64_t from,
                           int64_t to, const std::optional<ttc::Rect>& box, const io::TtcSeries& gt_ttc) {
  ttc::DivergenceTruth truth;
  if (!gt_div_.empty()) {
    auto t = ttc::ReadDivergenceCsv(gt_div_);
    if (!t.ok()) return Fail(t.status());
    truth = std::move(t).value();
  }
  truth.ttc = gt_ttc;
  std::ofstream csv;
  if (!csv_.empty()) {
    csv.open(csv_);
    if (!csv) return Fail(Status::IoError("cannot write " + csv_));
    csv << "method,t0_us,t1_us,n_events,divergence,ttc_s,valid,gt_divergence,error_percent,runtime_ms,reason\n"
        << std::setprecision(9);
  }
  const auto cell = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string(); };
  nlohmann::json all = nlohmann::json::array();
  std::vector<std::pair<std::string, ttc::DivergenceBatches>> runs;
  for (ttc::TtcMethod m : methods) {
    ttc::TtcRunOptions o = opt_;
    o.method = m;
    ttc::TtcRunner runner(in, o);
    const TerminalProgress line(ctx_.err, std::string("ttc ") + ttc::TtcMethodName(m) + " batches");
    auto r = ttc::RunBatches(&runner, from, to, *batch_us_, truth, line.progress());
    if (!r.ok()) return Fail(r.status());
    nlohmann::json j;
    j["method"] = ttc::TtcMethodName(m);
    if (box) j["box"] = RectJson(*box);  // else the boxes' track
    else j["track"] = in.track.track_id();
    j["batch_us"] = *batch_us_;
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& b : r->batches) {
      nlohmann::json row;
      row["t0_us"] = b.t0_us;
      row["t1_us"] = b.t1_us;
      PutEstimate(b.estimate, &row);
      if (!b.estimate.valid) row["reason"] = b.reason;
      row["gt_divergence"] = JsonNumber(b.gt_divergence);
      row["error_percent"] = JsonNumber(b.error_percent);
      rows.push_back(row);
      if (csv.is_open()) {
        std::string reason = b.estimate.valid ? "" : b.reason;
        std::replace(reason.begin(), reason.end(), ',', ';');
        csv << j["method"].get<std::string>() << ',' << b.t0_us << ',' << b.t1_us << ',' << b.estimate.n_events << ','
            << (b.estimate.valid ? cell(b.estimate.a.z()) : "") << ','
            << (row["ttc_s"].is_null() ? "" : cell(b.estimate.ttc_s)) << ',' << (b.estimate.valid ? 1 : 0) << ','
            << cell(b.gt_divergence) << ',' << cell(b.error_percent) << ',' << b.estimate.runtime_ms << ',' << reason
            << '\n';
      }
    }
    j["batches"] = rows;
    j["valid_fraction"] = r->valid_fraction;
    j["scored"] = r->scored;
    j["divergence_error_percent"] = {{"median", JsonNumber(r->median_error_percent)},
                                     {"max", JsonNumber(r->max_error_percent)}};
    if (!json_) {
      ctx_.out << j["method"].get<std::string>() << ": " << r->batches.size() << " batches of " << *batch_us_
               << " us, " << std::lround(100 * r->valid_fraction) << " % valid";
      if (r->scored) ctx_.out << ", divergence error median " << r->median_error_percent << " %, max "
                              << r->max_error_percent << " % (" << r->scored << " scored)";
      ctx_.out << "\n";
      for (const auto& b : r->batches)
        if (!b.estimate.valid) ctx_.out << "  " << b.t0_us << " .. " << b.t1_us << " us: " << b.reason << "\n";
    }
    all.push_back(std::move(j));
    runs.emplace_back(ttc::TtcMethodName(m), std::move(r).value());
  }
  if (csv.is_open() && !csv) return Fail(Status::IoError("cannot write " + csv_));
  if (!table_.empty()) {
    std::ofstream f(table_);
    const bool md = table_.size() > 3 && table_.substr(table_.size() - 3) == ".md";
    f << (md ? ttc::BatchesMarkdown(runs) : ttc::BatchesCsv(runs));
    if (!f) return Fail(Status::IoError("cannot write " + table_));
  }
  if (json_) ctx_.out << (methods.size() == 1 ? all[0] : nlohmann::json{{"methods", all}}).dump(2) << "\n";
  return kExitOk;
}

}  // namespace

std::unique_ptr<Command> MakeTtcCommand(CommandContext ctx) { return std::make_unique<TtcCommand>(ctx); }

}  // namespace saccade::cli
