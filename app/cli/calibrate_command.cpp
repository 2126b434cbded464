// saccade-cli calibrate stereo --left PATHS --right PATHS --board COLSxROWS --square M
// [--detector sb|classic|auto] [--model radtan|equidistant] [--json] -o RIG:
// stereo calibration of two cameras from checkerboard image pairs; calibrate
// event-rgb: an event + RGB rig from a blinking board; calibrate event: an event
// camera alone (calibrate_event.cpp); calibrate convert: rig files.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "engine/core/json_file.h"
#include "app/cli/calibrate_event.h"
#include "app/cli/commands.h"
#include "app/cli/input_options.h"
#include "calibration/calibrate.h"
#include "calibration/corner_truth.h"
#include "calibration/event_rgb.h"
#include "calibration/time_offset.h"
#include "engine/io/frames.h"
#include "engine/session/session_file.h"
#include "calibration/rig_files.h"

namespace saccade::cli {

namespace {

namespace fs = std::filesystem;

// Files as given; a folder stands for its images in name order.
std::vector<std::string> ExpandImages(const std::vector<std::string>& in) {
  std::vector<std::string> out;
  for (const auto& p : in) {
    if (!fs::is_directory(p)) {
      out.push_back(p);
      continue;
    }
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(p)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff")
        files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    out.insert(out.end(), files.begin(), files.end());
  }
  return out;
}

nlohmann::json MonoJson(const calib::MonoResult& m) {
  const CameraModel& c = m.camera;
  return {{"rms_px", m.rms_px},
          {"mean_px", m.mean_px},
          {"per_view_mean_px", m.per_view_mean_px},
          {"per_view_rms_px", m.per_view_rms_px},
          {"K", {{c.fx(), 0.0, c.cx()}, {0.0, c.fy(), c.cy()}, {0.0, 0.0, 1.0}}},
          {"dist", c.distortion_coeffs()},
          {"distortion_model", DistortionModelName(c.distortion_model())},
          {"intrinsics_std", m.intrinsics_std},
          {"used_views", m.views},
          {"outlier_views", m.outlier_views},
          {"width", c.width()},
          {"height", c.height()}};
}

// The joint refinement's cameras and uncertainties (the stereo figures are its own).
nlohmann::json JointJson(const calib::StereoResult& s) {
  const auto camera = [](const CameraModel& c, const std::array<double, 9>& sd) {
    return nlohmann::json{{"K", {{c.fx(), 0.0, c.cx()}, {0.0, c.fy(), c.cy()}, {0.0, 0.0, 1.0}}},
                          {"dist", c.distortion_coeffs()},
                          {"std", {{"fx", sd[0]}, {"fy", sd[1]}, {"cx", sd[2]}, {"cy", sd[3]},
                                   {"dist", {sd[4], sd[5], sd[6], sd[7], sd[8]}}}}};
  };
  if (!s.joint_refined) return {{"done", false}, {"opencv_rms_px", s.opencv_rms_px}};
  return {{"done", true},
          {"opencv_rms_px", s.opencv_rms_px},
          {"first", camera(s.first_camera, s.first_std)},
          {"second", camera(s.second_camera, s.second_std)},
          {"rotation_std_deg", s.rotation_std_deg},
          {"translation_std", s.translation_std},
          // Per pair, in the order of per_view_rms_px; empty with --equal-view-weights.
          {"view_weights", {{"first", s.first_view_weights}, {"second", s.second_view_weights}}}};
}

class CalibrateCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("calibrate", "Calibrate cameras from checkerboard views");
    sub_->require_subcommand(1);
    stereo_ = sub_->add_subcommand("stereo", "Stereo calibration from image pairs (the first camera of the pair "
                                             "becomes the rig's first camera)");
    stereo_->add_option("--left", left_, "Images of the first camera (files or a folder)")->required();
    stereo_->add_option("--right", right_, "Images of the second camera, in the same order")->required();
    stereo_->add_option("--board", board_, "Inner corners, COLSxROWS (e.g. 9x6)")->required();
    stereo_->add_option("--square", square_, "Side of a square (its unit is the unit of T)")->required();
    stereo_->add_option("--detector", detector_, "sb, classic or auto (sb, then classic)")->capture_default_str();
    stereo_->add_option("--model", model_, "radtan or equidistant")->capture_default_str();
    stereo_->add_flag("--json", json_, "Print the results as JSON");
    AddModelFlags(stereo_);
    stereo_->add_option("-o,--output", out_, "Rig file: .json (Saccade), .yml (OpenCV), *camchain.yaml (Kalibr)");

    er_ = sub_->add_subcommand("event-rgb", "Event + RGB rig calibration from a blinking-checkerboard recording");
    auto* session = er_->add_option("--session", session_, "Session (a calibration-rig session carries the board)");
    er_->add_option("--events", events_, "Event recording")->excludes(session);
    er_->add_option("--frames", frames_, "RGB video or image folder with timestamps")->excludes(session);
    er_->add_option("--board", board_, "Inner corners, COLSxROWS (default: the session's board)");
    er_->add_option("--square", square_, "Side of a square, metres (default: the session's board)");
    er_->add_option("--blink-period-us", blink_.period_us, "The screen's flash period, us")->capture_default_str();
    er_->add_option("--time-offset-us", blink_.rgb_time_offset_us,
                    "Added to RGB timestamps to pair the frames with the poses (the offset is then also measured)");
    er_->add_option("--rgb-exposure-us", rgb_exposure_us_,
                    "The RGB exposure, us: with it the clocks' offset is measured from the blink (default: the session's)");
    er_->add_option("--detector", detector_, "sb, classic or auto")->capture_default_str();
    er_->add_option("--model", model_, "radtan or equidistant")->capture_default_str();
    er_->add_flag("--json", json_, "Print the results as JSON");
    AddModelFlags(er_);
    er_->add_option("-o,--output", out_, "Rig file: .json (Saccade), .yml (OpenCV), *camchain.yaml (Kalibr)");
    AddInputOptions(er_, &input_);

    ev_ = sub_->add_subcommand("event", "An event camera alone from blinking-checkerboard recordings (each still pose "
                                        "is one view; the flash period is measured)");
    AddCalibrateEventOptions(ev_, &event_args_);

    convert_ = sub_->add_subcommand("convert", "Convert a rig file between formats (Saccade JSON, OpenCV YAML, Kalibr "
                                               "camchain; a MATLAB stereoParameters JSON export is read too)");
    convert_->add_option("input", convert_in_, "Rig file to read")->required();
    convert_->add_option("output", convert_out_, "Rig file to write: .json, .yml or *camchain.yaml")->required();
  }

  void AddModelFlags(CLI::App* app) {
    app->add_flag("--fix-k3", fix_k3_, "Hold k3 at zero (MATLAB's default of two radial coefficients)");
    app->add_flag("--fix-aspect", fix_aspect_, "Hold the aspect ratio fx / fy");
    app->add_flag("--zero-tangential", zero_tangential_, "No tangential distortion (p1 = p2 = 0)");
    app->add_flag("--equal-view-weights", equal_view_weights_,
                  "Stereo: every view counts alike in the joint refinement (default: by the inverse of its RMS)");
  }

  void ApplyModelFlags(calib::MonoOptions* mo) const {
    mo->fix_k3 = fix_k3_;
    mo->fix_aspect = fix_aspect_;
    mo->zero_tangential = zero_tangential_;
    mo->weight_views = !equal_view_weights_;
  }

  int Run() override {
    if (convert_->parsed()) return RunConvert();
    if (ev_->parsed()) return RunCalibrateEvent(event_args_, *ev_, ctx_);
    return er_->parsed() ? RunEventRgb() : RunStereo();
  }

  // Writes a rig file, with a note on stderr for what the format changed.
  Status WriteRig(const std::string& path, const Rig& rig) {
    std::vector<std::string> notes;
    SACCADE_RETURN_IF_ERROR(calib::WriteRigFile(path, rig, &notes));
    for (const auto& n : notes) ctx_.err << "saccade-cli calibrate: note: " << n << "\n";
    return Status::Ok();
  }

  int RunConvert() {
    auto rig = calib::ReadRigFile(convert_in_);
    if (!rig.ok()) return Fail(rig.status());
    if (Status st = WriteRig(convert_out_, *rig); !st.ok()) return Fail(st);
    const auto& t = rig->rgb_from_event.translation;
    ctx_.out << "wrote " << convert_out_ << ": " << rig->event_camera.width() << "x" << rig->event_camera.height()
             << " and " << rig->rgb_camera.width() << "x" << rig->rgb_camera.height() << " cameras, baseline "
             << t.norm() << " (T = [" << t.x() << ", " << t.y() << ", " << t.z() << "])\n";
    return kExitOk;
  }

  int RunStereo() {
    auto board = calib::CheckerboardOptions::Parse(board_, square_);
    if (!board.ok()) return Fail(board.status());
    const auto detector = calib::ParseDetector(detector_);
    if (!detector) return Fail(Status::InvalidArgument("--detector '" + detector_ + "' is not sb, classic or auto"));
    calib::MonoOptions mo;
    ApplyModelFlags(&mo);
    if (model_ == "radtan") mo.model = DistortionModel::kRadTan;
    else if (model_ == "equidistant") mo.model = DistortionModel::kEquidistant;
    else return Fail(Status::InvalidArgument("--model '" + model_ + "' is not radtan or equidistant"));
    if (Status st = calib::CheckModelOptions(mo); !st.ok()) return Fail(st);
    if (!out_.empty()) {
      auto f = calib::RigFormatOf(out_);
      if (!f.ok()) return Fail(f.status());
    }
    const auto left = ExpandImages(left_), right = ExpandImages(right_);
    if (left.size() != right.size())
      return Fail(Status::InvalidArgument(std::to_string(left.size()) + " left and " + std::to_string(right.size()) +
                                          " right images: give them in pairs"));
    auto l = calib::DetectCornersInFiles(left, *board, *detector);
    if (!l.ok()) return Fail(l.status());
    auto r = calib::DetectCornersInFiles(right, *board, *detector);
    if (!r.ok()) return Fail(r.status());
    std::vector<std::string> skipped;
    auto s = calib::CalibrateStereo(*l, *r, *board, mo, &skipped);
    if (!s.ok()) return Fail(s.status());
    if (!out_.empty()) {
      Rig rig;
      rig.event_camera = s->first_camera;
      rig.rgb_camera = s->second_camera;
      rig.rgb_from_event = s->second_from_first;
      if (Status st = WriteRig(out_, rig); !st.ok()) return Fail(st);
    }
    const auto& R = s->second_from_first.rotation;
    const auto& T = s->second_from_first.translation;
    if (json_) {
      nlohmann::json j;
      j["left"] = MonoJson(s->first);
      j["right"] = MonoJson(s->second);
      j["stereo"] = {{"rms_px", s->rms_px},
                     {"per_view_rms_px", s->per_view_rms_px},
                     {"pairs", s->pairs},
                     {"R", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
                     {"T", {T.x(), T.y(), T.z()}},
                     {"epipolar_px", s->epipolar_px},
                     {"outlier_views", s->outlier_views},
                     {"skipped_pairs", skipped},
                     {"joint_refinement", JointJson(*s)}};
      nlohmann::json det = nlohmann::json::object();
      for (const auto* views : {&*l, &*r})
        for (const auto& v : *views) det[v.name] = v.found ? v.detector : "none";
      j["detector"] = det;
      ctx_.out << DumpJson(j, 2) << "\n";
    } else {
      ctx_.out << "first camera: RMS " << s->first.rms_px << " px over " << s->first.views.size()
               << " views; second camera: RMS " << s->second.rms_px << " px over " << s->second.views.size()
               << " views\nstereo: RMS " << s->rms_px << " px over " << s->pairs.size() << " pairs, epipolar "
               << s->epipolar_px << " px, T = [" << T.x() << ", " << T.y() << ", " << T.z() << "] (board units)\n";
      if (!skipped.empty()) {
        ctx_.out << "pairs without the pattern in both images:";
        for (const auto& n : skipped) ctx_.out << " " << n;
        ctx_.out << "\n";
      }
      if (!s->outlier_views.empty()) {
        ctx_.out << "proposed outlier pairs (error above median + 3 MAD):";
        for (const auto& n : s->outlier_views) ctx_.out << " " << n;
        ctx_.out << "\n";
      }
      if (!out_.empty()) ctx_.out << "wrote " << out_ << "\n";
    }
    return kExitOk;
  }

 private:
  int RunEventRgb();

  CLI::App* stereo_ = nullptr;
  CLI::App* er_ = nullptr;
  CLI::App* convert_ = nullptr;
  CLI::App* ev_ = nullptr;
  CalibrateEventArgs event_args_;
  std::string convert_in_, convert_out_;
  std::string session_, events_, frames_;
  calib::BlinkOptions blink_;
  int64_t rgb_exposure_us_ = 0;
  InputArgs input_;
  std::vector<std::string> left_, right_;
  std::string board_, detector_ = "auto", model_ = "radtan", out_;
  double square_ = 1;
  bool json_ = false;
  bool fix_k3_ = false, fix_aspect_ = false, zero_tangential_ = false, equal_view_weights_ = false;
};

}  // namespace

int CalibrateCommand::RunEventRgb() {
  std::string events = events_, frames = frames_, rig_path, gt_poses, gt_corners;
  std::string board_text = board_;
  double square = square_;
  bool square_given = er_->count("--square") > 0;
  if (!session_.empty()) {
    auto s = ReadSessionFile(session_, input_.open.allow_outside_paths);
    if (!s.ok()) return Fail(s.status());
    events = s->source("events");
    frames = s->source("frames");
    if (!s->rig.empty()) rig_path = s->resolve(s->rig);
    if (s->gt.count("poses") && s->gt.count("corners"))
      gt_poses = s->resolve(s->gt.at("poses")), gt_corners = s->resolve(s->gt.at("corners"));
    if (s->board.is_object()) {
      if (board_text.empty() && s->board.contains("inner_cols"))
        board_text = std::to_string(s->board["inner_cols"].get<int>()) + "x" + std::to_string(s->board["inner_rows"].get<int>());
      if (!square_given && s->board.contains("square_m")) square = s->board["square_m"].get<double>(), square_given = true;
      if (er_->count("--blink-period-us") == 0 && s->board.contains("blink_period_us"))
        blink_.period_us = s->board["blink_period_us"].get<int64_t>();
      if (er_->count("--rgb-exposure-us") == 0 && s->board.contains("rgb_exposure_us"))
        rgb_exposure_us_ = s->board["rgb_exposure_us"].get<int64_t>();
    }
  }
  if (events.empty() || frames.empty()) return Fail(Status::InvalidArgument("give --session, or --events and --frames"));
  if (board_text.empty() || !square_given) return Fail(Status::InvalidArgument("give --board COLSxROWS and --square (the session has no board)"));
  auto board = calib::CheckerboardOptions::Parse(board_text, square);
  if (!board.ok()) return Fail(board.status());
  const auto detector = calib::ParseDetector(detector_);
  if (!detector) return Fail(Status::InvalidArgument("--detector '" + detector_ + "' is not sb, classic or auto"));
  calib::MonoOptions mo;
  ApplyModelFlags(&mo);
  if (model_ == "equidistant") mo.model = DistortionModel::kEquidistant;
  else if (model_ != "radtan") return Fail(Status::InvalidArgument("--model '" + model_ + "' is not radtan or equidistant"));
  if (Status st = calib::CheckModelOptions(mo); !st.ok()) return Fail(st);
  if (!out_.empty()) {
    auto f = calib::RigFormatOf(out_);
    if (!f.ok()) return Fail(f.status());
  }
  auto rec = OpenInput(events, input_, ctx_.err);
  if (!rec.ok()) return Fail(rec.status());
  auto fr = io::OpenFrames(frames);
  if (!fr.ok()) return Fail(fr.status());
  Result<std::vector<calib::PosePair>> pairs = Status::Failure("not run");
  std::vector<calib::BlinkFrame> blink;  // the flash periods, for the clocks' offset
  {
    const TerminalProgress line(ctx_.err);
    pairs = calib::ExtractPosePairs((*rec)->events.span(), (*rec)->info.width, (*rec)->info.height, fr->get(), *board,
                                    blink_, *detector, line.progress(), &blink);
  }
  if (!pairs.ok()) return Fail(pairs.status());
  auto r = calib::CalibrateEventRgb(std::move(pairs).value(), *board, mo);
  if (!r.ok()) return Fail(r.status());
  // The clocks' offset from the blink, when the exposure is known; a pairing offset
  // far from it is redone with it.
  std::optional<calib::TimeOffsetEstimate> offset;
  std::string offset_why;
  if (rgb_exposure_us_ > 0) {
    const TerminalProgress line(ctx_.err);
    calib::TimeOffsetOptions to;
    to.exposure_us = rgb_exposure_us_;
    auto est = calib::EstimateRgbTimeOffset((*rec)->events.span(), blink, r->poses, fr->get(), *board, blink_.period_us,
                                            to, line.progress());
    if (est.ok()) {
      offset = *est;
      if (std::llabs(est->offset_us - blink_.rgb_time_offset_us) > blink_.edge_margin_us / 2) {
        blink_.rgb_time_offset_us = est->offset_us;
        auto again = calib::ExtractPosePairs((*rec)->events.span(), (*rec)->info.width, (*rec)->info.height, fr->get(),
                                             *board, blink_, *detector, line.progress());
        if (!again.ok()) return Fail(again.status());
        auto r2 = calib::CalibrateEventRgb(std::move(again).value(), *board, mo);
        if (!r2.ok()) return Fail(r2.status());
        r = std::move(r2);
      }
    } else {
      offset_why = est.status().message();
    }
  } else {
    offset_why = "not measured: give --rgb-exposure-us (the RGB camera's exposure)";
  }
  Rig rig = r->rig();
  if (offset) rig.rgb_time_offset_us = offset->offset_us;
  if (!out_.empty())
    if (Status st = WriteRig(out_, rig); !st.ok()) return Fail(st);
  std::optional<calib::RigDifference> diff;
  if (!rig_path.empty()) {
    auto ref = ReadRigJson(rig_path);
    if (ref.ok()) diff = calib::CompareRigs(rig, *ref);
  }
  // The corners found against the simulator's true corners (sessions that have them).
  std::optional<calib::CornerError> corner_error;
  if (!gt_poses.empty()) {
    auto truth = calib::ReadCornerTruth(gt_poses, gt_corners);
    if (!truth.ok()) return Fail(truth.status());
    corner_error = calib::CornerErrors(r->poses, *truth);
  }
  const auto& st = r->stereo;
  if (json_) {
    nlohmann::json j;
    j["event"] = MonoJson(st.first);
    j["rgb"] = MonoJson(st.second);
    const auto& R = st.second_from_first.rotation;
    const auto& T = st.second_from_first.translation;
    j["stereo"] = {{"rms_px", st.rms_px}, {"per_view_rms_px", st.per_view_rms_px}, {"pairs", st.pairs},
                   {"R", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
                   {"T", {T.x(), T.y(), T.z()}}, {"epipolar_px", st.epipolar_px}, {"outlier_views", st.outlier_views},
                   {"joint_refinement", JointJson(st)}};
    j["transfer_error_px"] = r->transfer_error_px;
    j["infinite_homography_error_px"] = r->infinite_homography_error_px;
    const auto& tf = r->transfer;
    const auto err = [](const calib::TransferError& e) { return nlohmann::json{{"mean", e.mean_px}, {"rms", e.rms_px}}; };
    const auto mat = [](const Eigen::Matrix3d& m) {
      return nlohmann::json{{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}};
    };
    // paper001: Eqs. 3-6 as written; plane: through each view's board plane; infinite: K_rgb R K_ev^-1.
    j["transfer"] = {{"paper001_px", err(tf.paper001)},
                     {"plane_px", err(tf.plane)},
                     {"infinite_homography_px", err(tf.infinite_homography)},
                     {"paper001_normalised_px", err(tf.paper001_normalised)},
                     {"paper001_matrix", mat(tf.matrix.mean)},
                     {"paper001_matrix_std", mat(tf.matrix.std)},
                     {"corners", tf.corners}};

    nlohmann::json poses = nlohmann::json::array();
    for (const auto& p : r->poses)
      poses.push_back({{"name", p.event.name}, {"t0_us", p.still.t0_us}, {"t1_us", p.still.t1_us},
                       {"event_found", p.event.found}, {"rgb_found", p.rgb.found}, {"rgb_t_us", p.rgb_t_us}});
    j["poses"] = poses;
    if (offset) {
      j["time_offset_us"] = offset->offset_us;
      j["time_offset_std_us"] = offset->std_us;
      j["time_offset"] = {{"fine_us", offset->fine_us}, {"coarse_us", offset->coarse_us},
                          {"coarse_spread_us", offset->coarse_spread_us}, {"coarse_poses", offset->coarse_poses}, {"period_us", offset->period_us},
                          {"board_on_phase_us", offset->board_on_phase_us}, {"board_off_phase_us", offset->board_off_phase_us},
                          {"screen_switch_us", offset->ramp_us}, {"contrast_ratio", offset->contrast_ratio},
                          {"frames", offset->frames}, {"residual_rms", offset->residual_rms}};
      if (!offset->note.empty()) j["time_offset"]["note"] = offset->note;
    } else {
      j["time_offset_us"] = nullptr;
      j["time_offset_std_us"] = nullptr;
      j["time_offset"] = {{"reason", offset_why}};
    }
    j["unused_poses"] = r->unused;
    if (corner_error) {
      const auto& c = *corner_error;
      j["corner_error_px"] = {
          {"event", {{"rms", c.event_rms_px}, {"max", c.event_max_px}, {"views", c.event_views},
                     {"bias", {c.event_bias_px.x, c.event_bias_px.y}}}},
          {"rgb", {{"rms", c.rgb_rms_px}, {"max", c.rgb_max_px}, {"views", c.rgb_views},
                   {"bias", {c.rgb_bias_px.x, c.rgb_bias_px.y}}}}};
    }
    if (diff) {
      j["vs_session_rig"] = {{"rotation_deg", diff->rotation_deg}, {"translation_mm", diff->translation_mm},
                             {"event_fx_percent", diff->event_fx_percent}, {"event_fy_percent", diff->event_fy_percent},
                             {"rgb_fx_percent", diff->rgb_fx_percent}, {"rgb_fy_percent", diff->rgb_fy_percent}};
      if (offset) j["vs_session_rig"]["time_offset_us"] = static_cast<double>(offset->offset_us - diff->reference_offset_us);
    }
    ctx_.out << DumpJson(j, 2) << "\n";
  } else {
    ctx_.out << r->poses.size() << " still poses, " << st.pairs.size() << " used\nevent camera: RMS " << st.first.rms_px
             << " px, mean " << st.first.mean_px << " px; RGB camera: RMS " << st.second.rms_px << " px, mean "
             << st.second.mean_px << " px; stereo RMS " << st.rms_px << " px\n"
             << "event -> RGB transfer, mean / RMS over " << r->transfer.corners << " corners: at the pattern's depth "
             << r->transfer.plane.mean_px << " / " << r->transfer.plane.rms_px << " px, infinite homography "
             << r->transfer.infinite_homography.mean_px << " / " << r->transfer.infinite_homography.rms_px
             << " px, paper 001's Eqs. 3-6 " << r->transfer.paper001.mean_px << " / " << r->transfer.paper001.rms_px
             << " px\n";
    if (offset)
      ctx_.out << "RGB clock offset: " << offset->offset_us << " +- " << offset->std_us << " us (t_event = t_rgb + offset; "
               << offset->frames << " frames)" << (offset->note.empty() ? std::string() : "; " + offset->note) << "\n";
    else
      ctx_.out << "RGB clock offset " << offset_why << "\n";
    if (corner_error)
      ctx_.out << "corners against the truth: event " << corner_error->event_rms_px << " px RMS, RGB "
               << corner_error->rgb_rms_px << " px RMS\n";
    if (diff)
      ctx_.out << "against the session's rig: rotation " << diff->rotation_deg << " deg, translation "
               << diff->translation_mm << " mm, focal lengths " << diff->event_fx_percent << " / " << diff->rgb_fx_percent << " %\n";
    if (!out_.empty()) ctx_.out << "wrote " << out_ << "\n";
  }
  return kExitOk;
}

std::unique_ptr<Command> MakeCalibrateCommand(CommandContext ctx) { return std::make_unique<CalibrateCommand>(ctx); }

}  // namespace saccade::cli
