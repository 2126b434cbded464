// forward-collision: paper 000's FCWD set-up. The host car drives towards a car
// stopped in its lane and brakes at the minimum safe distance, coming to rest
// `stop_gap_m` behind it at the end of the sequence. A 1280x720 telephoto event
// camera (~22 deg horizontal) and a 20 Hz 1920x1200 RGB camera 7.5 cm to its right.
#include <cmath>

#include "engine/sim/scenarios.h"

namespace saccade::sim {

namespace {

class ForwardCollision final : public Scenario {
 public:
  std::string name() const override { return "forward-collision"; }
  std::string description() const override {
    return "host car brakes behind a stopped car (paper 000 FCWD); GT TTC, distance, boxes in both cameras";
  }
  double default_duration_s() const override { return 10.0; }
  std::vector<ScenarioOption> options() const override {
    return {{"speed_mps", "8", "host speed before braking, m/s"},
            {"decel_mps2", "4", "braking deceleration, m/s^2"},
            {"stop_gap_m", "5", "distance left to the car ahead when the host stops, m"},
            {"lane_offset_m", "0", "lateral offset of the car ahead, m"},
            {"camera_height_m", "1.3", "camera height above the road, m"},
            {"hfov_deg", "22", "event camera horizontal field of view, degrees"}};
  }

  Result<ScenarioSpec> build(const ScenarioParams& p) const override {
    ScenarioSpec s;
    s.name = name();
    s.duration_s = p.duration_s > 0 ? p.duration_s : default_duration_s();
    const double v0 = OptionNumber(p, "speed_mps", 8), decel = OptionNumber(p, "decel_mps2", 4);
    const double gap = OptionNumber(p, "stop_gap_m", 5), lane = OptionNumber(p, "lane_offset_m", 0);
    const double height = OptionNumber(p, "camera_height_m", 1.3);
    if (v0 <= 0 || decel <= 0 || gap <= 0.5 || height <= 0.2)
      return Status::InvalidArgument("forward-collision needs speed_mps > 0, decel_mps2 > 0, stop_gap_m > 0.5, camera_height_m > 0.2");
    const double t_brake = std::max(0.0, s.duration_s - v0 / decel);
    // Braking starts at the minimum safe distance v^2 / (2 a) + gap.
    const double d0 = v0 * t_brake + v0 * v0 / (2 * decel) + gap;

    s.rig.event_camera = CameraWithFov(1280, 720, OptionNumber(p, "hfov_deg", 22));
    // Tiled event steps: the sky and the far facades are not rendered at the pace of
    // the road under the car (15 % of the pixels; docs/SIMULATION.md, "Tiled steps").
    s.events.tile_px = 16;
    s.rig.rgb_camera = CameraWithFov(1920, 1200, 30);
    s.rig.rgb_from_event.translation = Eigen::Vector3d(-0.075, 0, 0);  // the RGB camera sits 7.5 cm to the right
    s.event_camera_motion = BrakeToStop(Pose(Eigen::Vector3d::Zero()), Eigen::Vector3d::UnitZ(), v0, t_brake, decel);

    const unsigned seed = p.seed;
    Scene& sc = s.scene;
    sc.objects.push_back(Ground(height, Road(3.5, seed)));
    const auto facade = [&](unsigned k) {
      return Patch(Noise(1.5, Rgb(0.55f, 0.5f, 0.45f), 0.3, seed + k),
                   Checker(1.8, Rgb(0.25f, 0.3f, 0.38f), Rgb(0.62f, 0.6f, 0.55f)), 0, 1.0, 1e4, 5.0);
    };
    sc.objects.push_back(Wall(Eigen::Vector3d(-7, height - 8, -20), Eigen::Vector3d::UnitZ(), 600, 8, facade(11)));
    sc.objects.push_back(Wall(Eigen::Vector3d(7, height - 8, 580), -Eigen::Vector3d::UnitZ(), 600, 8, facade(12)));
    sc.objects.push_back(Wall(Eigen::Vector3d(-60, height - 25, 450), Eigen::Vector3d::UnitX(), 120, 25,
                              Noise(6, Rgb(0.45f, 0.52f, 0.45f), 0.4, seed + 13)));
    s.ttc_object = static_cast<int>(sc.objects.size());
    sc.objects.push_back(Car("lead", Eigen::Vector3d(lane, height, d0), 1.8, 1.5, 4.4, Rgb(0.7f, 0.72f, 0.75f),
                             Static(Pose(Eigen::Vector3d::Zero())), 1));
    s.ttc_surface_z = 2.2;  // rear face: half the car's length behind its centre
    sc.objects.push_back(Car("parked", Eigen::Vector3d(4.2, height, d0 * 0.55 + 10), 1.8, 1.45, 4.2,
                             Rgb(0.55f, 0.12f, 0.1f), Static(Pose(Eigen::Vector3d::Zero())), 2));
    return s;
  }
};

}  // namespace

std::unique_ptr<Scenario> MakeForwardCollision() { return std::make_unique<ForwardCollision>(); }

}  // namespace saccade::sim
