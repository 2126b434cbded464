// slider: paper 000's Slider set-up. A camera on a rail approaches a 1:24 car
// model at 500, 750 or 1000 mm/s; the RGB camera shares the optical axis through
// a beam splitter (identity extrinsics, different intrinsics).
#include <cmath>

#include "engine/sim/scenarios.h"

namespace saccade::sim {

namespace {

class Slider final : public Scenario {
 public:
  std::string name() const override { return "slider"; }
  std::string description() const override {
    return "camera on a rail approaching a 1:24 car model (paper 000 Slider); GT TTC and boxes";
  }
  double default_duration_s() const override { return 0; }  // from the speed and travel
  std::vector<ScenarioOption> options() const override {
    return {{"speed_mm_s", "1000", "rail speed: 500, 750 or 1000 mm/s"},
            {"start_m", "1.25", "distance to the model's rear at the start, m"},
            {"travel_m", "0.9", "distance travelled, m"},
            {"accel_mps2", "4", "rail acceleration, m/s^2"}};
  }

  Result<ScenarioSpec> build(const ScenarioParams& p) const override {
    ScenarioSpec s;
    s.name = name();
    const double v = OptionNumber(p, "speed_mm_s", 1000) / 1000.0;
    const double start = OptionNumber(p, "start_m", 1.25), travel = OptionNumber(p, "travel_m", 0.9);
    const double accel = OptionNumber(p, "accel_mps2", 4);
    if (v <= 0 || accel <= 0 || travel <= 0 || travel >= start - 0.05)
      return Status::InvalidArgument("slider needs speed_mm_s > 0, accel_mps2 > 0 and 0 < travel_m < start_m - 0.05");
    const double t_start = 0.1;
    const double t_move = travel / v + v / accel;  // trapezoid: cruise + the two ramps
    s.duration_s = p.duration_s > 0 ? p.duration_s : t_start + t_move + 0.1;

    s.rig.event_camera = CameraWithFov(640, 480, 30);
    s.rig.rgb_camera = CameraWithFov(1280, 960, 26);  // same axis, another lens
    s.rgb_fps = 30;
    s.event_camera_motion = SliderProfile(Pose(Eigen::Vector3d::Zero()), Eigen::Vector3d::UnitZ(), v, accel, travel, t_start);

    // 1:24 model of a 1.8 x 1.5 x 4.4 m car.
    const double w = 1.8 / 24, h = 1.5 / 24, l = 4.4 / 24;
    const double table = 0.04;  // the camera's height above the table
    Scene& sc = s.scene;
    sc.sky = Rgb(0.8f, 0.8f, 0.78f);
    sc.objects.push_back(Ground(table, Checker(0.05, Rgb(0.55f, 0.45f, 0.35f), Rgb(0.45f, 0.36f, 0.28f))));
    sc.objects.push_back(Wall(Eigen::Vector3d(-1, table - 1.0, start + 0.6), Eigen::Vector3d::UnitX(), 2, 1.0,
                              Noise(0.08, Rgb(0.6f, 0.6f, 0.62f), 0.5, p.seed)));
    s.ttc_object = static_cast<int>(sc.objects.size());
    sc.objects.push_back(Car("model", Eigen::Vector3d(0, table, start), w, h, l, Rgb(0.15f, 0.3f, 0.65f),
                             Static(Pose(Eigen::Vector3d::Zero())), 1));
    s.ttc_surface_z = l / 2;
    return s;
  }
};

}  // namespace

std::unique_ptr<Scenario> MakeSlider() { return std::make_unique<Slider>(); }

}  // namespace saccade::sim
