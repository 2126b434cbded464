// saccade-cli calibrate stereo --left PATHS --right PATHS --board COLSxROWS --square M
// [--detector sb|classic|auto] [--model radtan|equidistant] [--json] -o RIG:
// stereo calibration of two cameras from checkerboard image pairs.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "app/cli/commands.h"
#include "calibration/calibrate.h"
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
    stereo_->add_option("-o,--output", out_, "Rig file: .json (Saccade), .yml (OpenCV), *camchain.yaml (Kalibr)");
  }

  int Run() override {
    auto board = calib::CheckerboardOptions::Parse(board_, square_);
    if (!board.ok()) return Fail(board.status());
    const auto detector = calib::ParseDetector(detector_);
    if (!detector) return Fail(Status::InvalidArgument("--detector '" + detector_ + "' is not sb, classic or auto"));
    calib::MonoOptions mo;
    if (model_ == "radtan") mo.model = DistortionModel::kRadTan;
    else if (model_ == "equidistant") mo.model = DistortionModel::kEquidistant;
    else return Fail(Status::InvalidArgument("--model '" + model_ + "' is not radtan or equidistant"));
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
      rig.event_camera = s->first.camera;
      rig.rgb_camera = s->second.camera;
      rig.rgb_from_event = s->second_from_first;
      if (Status st = calib::WriteRigFile(out_, rig); !st.ok()) return Fail(st);
      auto fmt = calib::RigFormatOf(out_);
      for (const CameraModel* c : {&rig.event_camera, &rig.rgb_camera})
        if (fmt.ok() && *fmt == calib::RigFormat::kKalibrCamchain && c->distortion_model() == DistortionModel::kRadTan &&
            std::fabs(c->distortion_coeffs()[4]) > 1e-12)
          ctx_.err << "saccade-cli calibrate: note: Kalibr's radtan has no k3; k3 = " << c->distortion_coeffs()[4]
                   << " was left out of " << out_ << "\n";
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
                     {"skipped_pairs", skipped}};
      nlohmann::json det = nlohmann::json::object();
      for (const auto* views : {&*l, &*r})
        for (const auto& v : *views) det[v.name] = v.found ? v.detector : "none";
      j["detector"] = det;
      ctx_.out << j.dump(2) << "\n";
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
  CLI::App* stereo_ = nullptr;
  std::vector<std::string> left_, right_;
  std::string board_, detector_ = "auto", model_ = "radtan", out_;
  double square_ = 1;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeCalibrateCommand(CommandContext ctx) { return std::make_unique<CalibrateCommand>(ctx); }

}  // namespace saccade::cli
