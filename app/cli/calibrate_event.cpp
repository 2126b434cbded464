#include "app/cli/calibrate_event.h"
#include "engine/core/media.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <optional>

#include "app/cli/cli_app.h"
#include "calibration/corner_truth.h"
#include "calibration/event_only.h"
#include "calibration/rig_files.h"
#include "engine/core/json_file.h"
#include "engine/session/session_file.h"

namespace saccade::cli {

namespace fs = std::filesystem;

void AddCalibrateEventOptions(CLI::App* app, CalibrateEventArgs* a) {
  auto* rec = app->add_option("--recordings", a->recordings,
                              "Event recordings of the blinking board: each still pose in them is one view");
  app->add_option("--session", a->session, "Session whose events to use (a calibration-rig session carries the board "
                                           "and the true camera)")
      ->excludes(rec);
  app->add_option("--board", a->board, "Inner corners, COLSxROWS (default: the session's board)");
  app->add_option("--square", a->square, "Side of a square (its unit is the unit of the poses; default: the session's)");
  app->add_option("--blink-period-us", a->period_us, "The screen's flash period, us (default: measured in each recording)");
  app->add_option("--detector", a->detector, "sb, classic or auto")->capture_default_str();
  app->add_option("--model", a->model, "radtan or equidistant")->capture_default_str();
  app->add_option("--corners", a->corners,
                  "share (the share of flash periods each pixel fired in), latency (refined on how late each pixel "
                  "fired after the switch: sub-pixel where the share image is nearly binary) or auto (whichever the "
                  "camera model fits better)")
      ->capture_default_str();
  app->add_flag("--fix-k3", a->fix_k3, "Hold k3 at zero");
  app->add_flag("--fix-aspect", a->fix_aspect, "Hold the aspect ratio fx / fy");
  app->add_flag("--zero-tangential", a->zero_tangential, "No tangential distortion (p1 = p2 = 0)");
  app->add_flag("--full-distortion", a->full_distortion,
                "Fit all five radtan coefficients even from fewer than 10 views (default: k1, k2 only then)");
  app->add_flag("--json", a->json, "Print the results as JSON");
  app->add_option("--views-dir", a->views_dir, "Folder to write each view's board image with its corners and "
                                               "coverage.png, the corners of all views over the sensor");
  app->add_option("-o,--output", a->out, "Camera file: .json (Saccade rig without RGB camera) or *camchain.yaml (Kalibr cam0)");
  AddInputOptions(app, &a->input);
}

namespace {

int Fail(const CommandContext& ctx, const Status& st) {
  ctx.err << "saccade-cli calibrate: " << st.message() << "\n";
  return ExitCodeFor(st.code());
}

std::string SafeName(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return s;
}

}  // namespace

int RunCalibrateEvent(CalibrateEventArgs& a, const CLI::App& app, CommandContext ctx) {
  std::vector<std::string> paths = a.recordings;
  std::string board_text = a.board, true_rig, gt_poses, gt_corners;
  double square = a.square;
  bool square_given = app.count("--square") > 0;
  if (!a.session.empty()) {
    auto s = ReadSessionFile(a.session, a.input.open.allow_outside_paths);
    if (!s.ok()) return Fail(ctx, s.status());
    const std::string ev = s->source("events");
    if (ev.empty()) return Fail(ctx, Status::InvalidArgument(a.session + ": the session has no events"));
    paths = {ev};
    if (!s->rig.empty()) true_rig = s->resolve(s->rig);
    if (s->gt.count("poses") && s->gt.count("corners"))
      gt_poses = s->resolve(s->gt.at("poses")), gt_corners = s->resolve(s->gt.at("corners"));
    if (s->board.is_object()) {
      if (board_text.empty() && s->board.contains("inner_cols"))
        board_text = std::to_string(s->board["inner_cols"].get<int>()) + "x" + std::to_string(s->board["inner_rows"].get<int>());
      if (!square_given && s->board.contains("square_m")) square = s->board["square_m"].get<double>(), square_given = true;
      if (app.count("--blink-period-us") == 0 && s->board.contains("blink_period_us"))
        a.period_us = s->board["blink_period_us"].get<int64_t>();
    }
  }
  if (paths.empty()) return Fail(ctx, Status::InvalidArgument("give --recordings FILE... or --session S"));
  if (board_text.empty() || !square_given)
    return Fail(ctx, Status::InvalidArgument("give --board COLSxROWS and --square (the inner corners and a square's side)"));
  auto board = calib::CheckerboardOptions::Parse(board_text, square);
  if (!board.ok()) return Fail(ctx, board.status());
  calib::EventCalibrationOptions opt;
  const auto detector = calib::ParseDetector(a.detector);
  if (!detector) return Fail(ctx, Status::InvalidArgument("--detector '" + a.detector + "' is not sb, classic or auto"));
  opt.detector = *detector;
  const auto corners = calib::ParseCornerSource(a.corners);
  if (!corners) return Fail(ctx, Status::InvalidArgument("--corners '" + a.corners + "' is not share, latency or auto"));
  opt.corners = *corners;
  if (a.model == "equidistant") opt.mono.model = DistortionModel::kEquidistant;
  else if (a.model != "radtan") return Fail(ctx, Status::InvalidArgument("--model '" + a.model + "' is not radtan or equidistant"));
  opt.mono.fix_k3 = a.fix_k3;
  opt.mono.fix_aspect = a.fix_aspect;
  opt.mono.zero_tangential = a.zero_tangential;
  if (Status st = calib::CheckModelOptions(opt.mono); !st.ok()) return Fail(ctx, st);
  opt.full_distortion = a.full_distortion;
  if (a.period_us < 0) return Fail(ctx, Status::InvalidArgument("--blink-period-us must be positive"));
  opt.estimate_period = a.period_us == 0;
  if (a.period_us > 0) opt.blink.period_us = a.period_us;
  if (!a.out.empty()) {
    auto f = calib::RigFormatOf(a.out);
    if (!f.ok()) return Fail(ctx, f.status());
    if (*f == calib::RigFormat::kOpenCvYaml)
      return Fail(ctx, Status::InvalidArgument(a.out + ": an OpenCV stereo file holds two cameras; write the event camera "
                                                       "to a .json or a *camchain.yaml file"));
  }
  std::vector<std::unique_ptr<io::Recording>> recs;
  std::vector<calib::EventRecordingInput> inputs;
  for (const auto& p : paths) {
    auto rec = OpenInput(p, a.input, ctx.err);
    if (!rec.ok()) return Fail(ctx, rec.status());
    if ((*rec)->info.width <= 0 || (*rec)->info.height <= 0)
      return Fail(ctx, Status::InvalidArgument(p + ": the sensor size is unknown: give --size WIDTHxHEIGHT"));
    calib::EventRecordingInput in;
    in.source = fs::path(p).filename().string();
    in.events = (*rec)->events.span();
    in.width = (*rec)->info.width;
    in.height = (*rec)->info.height;
    inputs.push_back(in);
    recs.push_back(std::move(rec).value());
  }
  Result<calib::EventCalibration> r = Status::Failure("not run");
  {
    const TerminalProgress line(ctx.err);
    r = calib::CalibrateEventCamera(inputs, *board, opt, line.progress());
  }
  if (!r.ok()) return Fail(ctx, r.status());
  const calib::MonoResult& m = r->mono;
  const CameraModel& cam = m.camera;
  std::optional<CameraModel> truth;
  if (!true_rig.empty()) {
    auto t = ReadRigJson(true_rig);
    if (t.ok()) truth = t->event_camera;
  }
  // The corners found against the simulator's true corners (sessions that have them).
  std::optional<calib::CornerError> corner_error;
  if (!gt_poses.empty()) {
    auto poses = calib::ReadCornerTruth(gt_poses, gt_corners);
    if (!poses.ok()) return Fail(ctx, poses.status());
    std::vector<calib::PosePair> found;
    for (const auto& v : r->views) {
      calib::PosePair p;
      p.still.t0_us = v.t0_us;
      p.still.t1_us = v.t1_us;
      p.event = v.corners;
      found.push_back(std::move(p));
    }
    corner_error = calib::CornerErrors(found, *poses);
  }
  if (!a.out.empty()) {
    Rig rig;
    rig.event_camera = cam;
    std::vector<std::string> notes;
    if (Status st = calib::WriteRigFile(a.out, rig, &notes); !st.ok()) return Fail(ctx, st);
    for (const auto& n : notes) ctx.err << "saccade-cli calibrate: note: " << n << "\n";
  }
  if (!a.views_dir.empty()) {
    std::error_code ec;
    fs::create_directories(a.views_dir, ec);
    for (const auto& v : r->views) {
      if (v.image.empty()) continue;
      const std::string file = (fs::path(a.views_dir) / (SafeName(v.name) + ".png")).string();
      if (Status st = media::WriteImage(file, calib::DrawEventView(v, *r, *board)); !st.ok()) return Fail(ctx, st);
    }
    const std::string file = (fs::path(a.views_dir) / "coverage.png").string();
    if (Status st = media::WriteImage(file, calib::DrawEventCoverage(*r, cam.width(), cam.height())); !st.ok())
      return Fail(ctx, st);
  }
  const auto sd = [&](size_t i) { return i < m.intrinsics_std.size() ? nlohmann::json(m.intrinsics_std[i]) : nlohmann::json(); };
  size_t used = 0, found = 0;
  for (const auto& v : r->views) used += v.used, found += v.corners.found;
  if (a.json) {
    nlohmann::json std_dist = nlohmann::json::array();
    for (size_t i = 4; i < m.intrinsics_std.size() && i < 4 + cam.distortion_coeffs().size(); ++i)
      std_dist.push_back(m.intrinsics_std[i]);
    nlohmann::json j;
    j["camera"] = {{"fx", cam.fx()}, {"fy", cam.fy()}, {"cx", cam.cx()}, {"cy", cam.cy()},
                   {"dist", cam.distortion_coeffs()}, {"distortion_model", DistortionModelName(cam.distortion_model())},
                   {"std", {{"fx", sd(0)}, {"fy", sd(1)}, {"cx", sd(2)}, {"cy", sd(3)}, {"dist", std_dist}}},
                   {"rms_px", m.rms_px}, {"mean_px", m.mean_px}, {"width", cam.width()}, {"height", cam.height()}};
    nlohmann::json views = nlohmann::json::array();
    for (const auto& v : r->views) {
      nlohmann::json jv = {{"source", v.source}, {"name", v.name}, {"t_us", v.t0_us}, {"t1_us", v.t1_us},
                           {"period_us", v.period_us}, {"periods", v.periods}, {"found", v.corners.found},
                           {"used", v.used}};
      jv["rms_px"] = v.used ? nlohmann::json(v.rms_px) : nlohmann::json();
      jv["mean_px"] = v.used ? nlohmann::json(v.mean_px) : nlohmann::json();
      if (!v.note.empty()) jv["note"] = v.note;
      views.push_back(jv);
    }
    j["views"] = views;
    j["views_used"] = used;
    j["outlier_views"] = m.outlier_views;
    j["coverage"] = r->coverage_fraction;
    const calib::CornerFits& fits = r->corner_fits;
    const bool refined = fits.latency_rms_px > 0;
    j["corners"] = {{"used", calib::CornerSourceName(fits.used)}, {"share_rms_px", fits.share_rms_px},
                    {"latency_rms_px", refined ? nlohmann::json(fits.latency_rms_px) : nlohmann::json()},
                    {"latency_views", r->latency_views},
                    {"latency_lead", refined ? nlohmann::json(fits.lead) : nlohmann::json()}};
    if (!r->model_note.empty()) j["model_note"] = r->model_note;
    if (truth)
      j["vs_truth"] = {{"fx_percent", 100.0 * (cam.fx() - truth->fx()) / truth->fx()},
                       {"fy_percent", 100.0 * (cam.fy() - truth->fy()) / truth->fy()},
                       {"cx_px", cam.cx() - truth->cx()}, {"cy_px", cam.cy() - truth->cy()}};
    if (corner_error)
      j["corners_vs_truth"] = {{"rms_px", corner_error->event_rms_px}, {"max_px", corner_error->event_max_px},
                               {"views", corner_error->event_views},
                               {"bias_px", {corner_error->event_bias_px.x, corner_error->event_bias_px.y}}};
    ctx.out << DumpJson(j, 2) << "\n";
    return kExitOk;
  }
  ctx.out << "event camera " << cam.width() << "x" << cam.height() << ": board found in " << found << " of "
          << r->views.size() << " views, " << used << " used; RMS " << m.rms_px << " px, mean " << m.mean_px << " px\n";
  ctx.out << "fx " << cam.fx() << " +- " << sd(0) << ", fy " << cam.fy() << " +- " << sd(1) << ", cx " << cam.cx()
          << " +- " << sd(2) << ", cy " << cam.cy() << " +- " << sd(3) << " px\n";
  for (const auto& v : r->views) {
    ctx.out << "  " << v.name << ": ";
    if (v.used) ctx.out << "RMS " << v.rms_px << " px, mean " << v.mean_px << " px (" << v.periods << " flash periods of "
                        << v.period_us << " us)";
    else ctx.out << "not used";
    if (!v.note.empty()) ctx.out << " - " << v.note;
    ctx.out << "\n";
  }
  if (!m.outlier_views.empty()) {
    ctx.out << "proposed outlier views (error above median + 3 MAD):";
    for (const auto& n : m.outlier_views) ctx.out << " " << n;
    ctx.out << "\n";
  }
  if (!r->model_note.empty()) ctx.out << "note: " << r->model_note << " (--full-distortion fits them)\n";
  ctx.out << calib::DescribeCornerFits(r->corner_fits) << "; " << r->latency_views << " views refined\n";
  ctx.out << "corners cover " << std::lround(100 * r->coverage_fraction) << " % of the sensor's 8 x 8 cells\n";
  if (truth)
    ctx.out << "against the session's camera: fx " << 100.0 * (cam.fx() - truth->fx()) / truth->fx() << " %, fy "
            << 100.0 * (cam.fy() - truth->fy()) / truth->fy() << " %, cx " << cam.cx() - truth->cx() << " px, cy "
            << cam.cy() - truth->cy() << " px\n";
  if (corner_error)
    ctx.out << "corners against the session's true corners: RMS " << corner_error->event_rms_px << " px, max "
            << corner_error->event_max_px << " px over " << corner_error->event_views << " views\n";
  if (!a.out.empty()) ctx.out << "wrote " << a.out << "\n";
  if (!a.views_dir.empty()) ctx.out << "wrote the views and coverage.png to " << a.views_dir << "\n";
  return kExitOk;
}

}  // namespace saccade::cli
