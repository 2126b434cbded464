// calibration-rig: paper 001's calibration. A screen shows a checkerboard that
// blinks against white; the event + RGB rig is held still at each of N poses
// covering the field of view and moved between them. Ground truth: both
// cameras' models (rig.json), every pose, every corner's true position in each
// camera, the still intervals.
//
// The event camera runs with a 2 ms refractory period here (a sensor bias
// setting), so each screen switch gives one event per pixel and polarity, as
// Metavision's blinking-pattern detection expects; set refractory_us to change it.
// adaptive_lambda defaults to 4 here for the same reason (see below).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>

#include "engine/sim/scenarios.h"

namespace saccade::sim {

namespace {

namespace fs = std::filesystem;

struct Board {
  int cols = 10, rows = 7;  // squares
  double square = 0.04, margin = 0.04;
  double width() const { return cols * square + 2 * margin; }
  double height() const { return rows * square + 2 * margin; }
  // Inner corner (i, j) in the screen's frame (origin at its top-left corner, y down).
  Eigen::Vector3d corner(int i, int j) const {
    return Eigen::Vector3d(margin + (i + 1) * square, margin + (j + 1) * square, 0);
  }
};

class CalibrationRig final : public Scenario {
 public:
  std::string name() const override { return "calibration-rig"; }
  std::string description() const override {
    return "blinking checkerboard on a screen seen by an event + RGB rig at many still poses (paper 001); GT intrinsics, "
           "extrinsics, poses, corners";
  }
  double default_duration_s() const override { return 0; }  // poses x (hold + move)
  std::vector<ScenarioOption> options() const override {
    return {{"poses", "20", "number of still poses (15 .. 25 covers the field of view)"},
            {"hold_s", "1.0", "time the rig stays still at each pose, s"},
            {"move_s", "0.5", "time to move between poses, s"},
            {"blink_period_ms", "10", "blink period of the screen, ms (board half, white half)"},
            {"square_m", "0.04", "side of a board square, m"},
            {"rgb_fps", "20", "RGB frame rate; 20 exposes every frame at the same blink phase, another rate sweeps "
                              "the phases (needed to measure the clock offset)"},
            {"rgb_subframes", "2", "renders averaged over each RGB exposure (more integrate the screen's switch "
                                   "more faithfully)"},
            {"rgb_offset_us", "0", "the RGB clock's offset: frame timestamps are written this much early (the rig's "
                                   "rgb_time_offset_us)"},
            {"lens", "radtan", "both cameras' lens model: radtan, or equidistant (fisheye, Kannala-Brandt k1..k4)",
             {"radtan", "equidistant"}}};
  }

  Result<ScenarioSpec> build(const ScenarioParams& p) const override {
    ScenarioSpec s;
    s.name = name();
    const int n = static_cast<int>(OptionNumber(p, "poses", 20));
    const double hold = OptionNumber(p, "hold_s", 1.0), move = OptionNumber(p, "move_s", 0.5);
    const double period = OptionNumber(p, "blink_period_ms", 10) / 1000.0;
    Board board;
    board.square = OptionNumber(p, "square_m", 0.04);
    board.margin = board.square;
    if (n < 2 || n > 200 || hold <= 0 || move <= 0 || period <= 0.002 || board.square <= 0.001)
      return Status::InvalidArgument("calibration-rig needs 2 <= poses <= 200, hold_s > 0, move_s > 0, "
                                     "blink_period_ms > 2, square_m > 0.001");
    s.duration_s = p.duration_s > 0 ? p.duration_s : n * (hold + move) - move;

    const auto lens = p.options.find("lens");
    const std::string lens_model = lens == p.options.end() ? "radtan" : lens->second;
    if (lens_model == "radtan") {
      s.rig.event_camera = CameraModel(640, 480, 562.0, 561.2, 318.6, 241.3, DistortionModel::kRadTan,
                                       {-0.12, 0.05, 0.0005, -0.0003, 0.0});
      s.rig.rgb_camera = CameraModel(1440, 1080, 1253.0, 1251.5, 721.2, 538.4, DistortionModel::kRadTan,
                                     {-0.08, 0.02, 0.0002, 0.0004, 0.0});
    } else if (lens_model == "equidistant") {
      // Wide lenses: theta_d = theta (1 + k1 theta^2 + k2 theta^4 + ...), shorter focal lengths.
      s.rig.event_camera = CameraModel(640, 480, 402.0, 401.3, 321.4, 238.7, DistortionModel::kEquidistant,
                                       {0.06, -0.02, 0.004, -0.001});
      s.rig.rgb_camera = CameraModel(1440, 1080, 905.0, 904.2, 718.6, 541.9, DistortionModel::kEquidistant,
                                     {0.04, -0.01, 0.002, 0.0});
    } else {
      return Status::InvalidArgument("calibration-rig: lens must be radtan or equidistant, not '" + lens_model + "'");
    }
    s.rig.rgb_from_event.rotation =
        (Eigen::AngleAxisd(0.8 * M_PI / 180, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(-0.4 * M_PI / 180, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    s.rig.rgb_from_event.translation = Eigen::Vector3d(-0.060, 0.002, 0.001);
    s.events.refractory_us = 2000;
    // With one event per switch, crossing times inside a 1 ms screen switch need
    // no fine sampling: larger steps keep the many switches cheap to simulate.
    s.events.adaptive_lambda = 4;
    // A step at most the switch time: steps of half the blink period would land at the
    // same phase of every switch and stop seeing the screen change (aliasing).
    s.events.max_step_us = 1000;
    s.rgb_exposure_s = 0.002;
    s.rgb_phase_s = period * 0.3;  // at 20 fps every frame is exposed while the board is shown
    s.rgb_fps = OptionNumber(p, "rgb_fps", 20);
    const double offset_us = OptionNumber(p, "rgb_offset_us", 0);
    if (s.rgb_fps < 1 || s.rgb_fps > 240 || std::fabs(offset_us) > 1e6)
      return Status::InvalidArgument("calibration-rig needs 1 <= rgb_fps <= 240 and |rgb_offset_us| <= 1000000");
    s.rgb_clock_offset_s = offset_us * 1e-6;
    s.rig.rgb_time_offset_us = std::llround(offset_us);
    s.rgb_subframes = static_cast<int>(OptionNumber(p, "rgb_subframes", 2));
    if (s.rgb_subframes < 1 || s.rgb_subframes > 64) return Status::InvalidArgument("calibration-rig needs 1 <= rgb_subframes <= 64");

    // The screen: its top-left corner at the world origin, facing -z.
    Scene& sc = s.scene;
    sc.sky = Rgb(0.35f, 0.35f, 0.37f);
    Object screen;
    screen.name = "screen";
    screen.shape = ShapeKind::kRect;
    screen.size = Eigen::Vector3d(board.width(), board.height(), 0);
    screen.textures = {BlinkingCheckerboard(board.cols, board.rows, board.square, board.margin, period)};
    screen.motion = Static(Pose(Eigen::Vector3d::Zero()));
    sc.objects.push_back(screen);
    sc.objects.push_back(Wall(Eigen::Vector3d(-1.5, -1.0, 0.03), Eigen::Vector3d::UnitX(), 3.5, 2.5,
                              Noise(0.2, Rgb(0.45f, 0.42f, 0.4f), 0.35, p.seed)));
    sc.objects.push_back(Ground(board.height() + 0.25, Noise(0.3, Rgb(0.35f, 0.3f, 0.25f), 0.3, p.seed + 1)));

    // Poses: the board seen from 0.45 - 0.9 m, tilted, landing in every part of both images.
    std::mt19937 rng(p.seed * 7919u + 17u);
    std::uniform_real_distribution<double> U(-1, 1);
    const Eigen::Vector3d centre(board.width() / 2, board.height() / 2, 0);
    std::vector<RigidTransform> poses;
    int attempts = 0;
    while (static_cast<int>(poses.size()) < n) {
      if (++attempts > 100000) return Status::Failure("could not place the calibration poses");
      const double dist = 0.55 + 0.3 * (0.5 + 0.5 * U(rng));
      const double yaw = 28 * U(rng) * M_PI / 180, pitch = 22 * U(rng) * M_PI / 180, roll = 12 * U(rng) * M_PI / 180;
      const Eigen::Matrix3d tilt =
          (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
      const Eigen::Vector3d forward = tilt * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d position = centre - forward * dist;
      // Aim off the board's centre so that it lands in different parts of the image.
      const Eigen::Vector3d aim = centre + Eigen::Vector3d(0.16 * U(rng), 0.12 * U(rng), 0);
      const Eigen::Vector3d look = (aim - position).normalized();
      const Eigen::Vector3d down = Eigen::AngleAxisd(roll, look) * (Eigen::Vector3d::UnitY() - look * look.y()).normalized();
      const RigidTransform world_from_event = Pose(position, LookRotation(look, down));
      if (!AllCornersVisible(board, world_from_event, s.rig)) continue;
      poses.push_back(world_from_event);
    }
    s.event_camera_motion = HoldAndMove(poses, hold, move);
    s.board = {{"inner_cols", board.cols - 1}, {"inner_rows", board.rows - 1}, {"square_m", board.square},
               {"blink_period_us", std::llround(period * 1e6)},
               {"rgb_exposure_us", std::llround(s.rgb_exposure_s * 1e6)}};

    s.extras.push_back([board, poses, hold, move](const ScenarioSpec& spec, const std::string& dir, SessionFile* session,
                                                   const Progress&) -> Status {
      const fs::path gt = fs::path(dir) / "gt";
      fs::create_directories(gt);
      std::ofstream pf(gt / "poses.csv"), cf(gt / "corners.csv");
      pf << "pose,t_still_begin_us,t_still_end_us,r00,r01,r02,r10,r11,r12,r20,r21,r22,tx,ty,tz\n"
         << std::setprecision(12);
      cf << "pose,camera,corner,x,y\n" << std::setprecision(10);
      for (size_t k = 0; k < poses.size(); ++k) {
        const double t0 = k * (hold + move), t1 = t0 + hold;
        if (t0 > spec.duration_s) break;
        // event_from_board: the board's frame is the screen's (world) frame.
        const RigidTransform event_from_board = poses[k].inverse();
        pf << k << ',' << std::llround(t0 * 1e6) << ',' << std::llround(std::min(t1, spec.duration_s) * 1e6);
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) pf << ',' << event_from_board.rotation(i, j);
        for (int i = 0; i < 3; ++i) pf << ',' << event_from_board.translation[i];
        pf << '\n';
        const RigidTransform rgb_from_board = spec.rig.rgb_from_event * event_from_board;
        for (int cam = 0; cam < 2; ++cam) {
          const CameraModel& c = cam == 0 ? spec.rig.event_camera : spec.rig.rgb_camera;
          const RigidTransform& x_from_board = cam == 0 ? event_from_board : rgb_from_board;
          int idx = 0;
          for (int j = 0; j < board.rows - 1; ++j)
            for (int i = 0; i < board.cols - 1; ++i) {
              const auto px = c.project(x_from_board.apply(board.corner(i, j)));
              if (px) cf << k << ',' << (cam == 0 ? "event" : "rgb") << ',' << idx << ',' << px->x() << ',' << px->y() << '\n';
              ++idx;
            }
        }
      }
      if (!pf || !cf) return Status::IoError("writing calibration ground truth failed");
      session->gt["poses"] = "gt/poses.csv";
      session->gt["corners"] = "gt/corners.csv";
      return Status::Ok();
    });
    return s;
  }

 private:
  static bool AllCornersVisible(const Board& b, const RigidTransform& world_from_event, const Rig& rig) {
    const RigidTransform event_from_world = world_from_event.inverse();
    const RigidTransform rgb_from_world = rig.rgb_from_event * event_from_world;
    for (int j = -1; j < b.rows; ++j)
      for (int i = -1; i < b.cols; ++i) {
        const Eigen::Vector3d p = b.corner(i, j);  // includes the board's outer corners
        for (int cam = 0; cam < 2; ++cam) {
          const CameraModel& c = cam == 0 ? rig.event_camera : rig.rgb_camera;
          const Eigen::Vector3d q = (cam == 0 ? event_from_world : rgb_from_world).apply(p);
          const auto px = c.project(q);
          const double m = 0.04 * c.width();
          if (!px || px->x() < m || px->y() < m || px->x() > c.width() - m || px->y() > c.height() - m) return false;
        }
      }
    return true;
  }
};

}  // namespace

std::unique_ptr<Scenario> MakeCalibrationRig() { return std::make_unique<CalibrationRig>(); }

}  // namespace saccade::sim
