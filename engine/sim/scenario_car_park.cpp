// car-park: paper 001's scene. A static rig watches a car park: pedestrians,
// cyclists and cars cross at different depths, some passing behind others,
// parked cars stand still. Ground truth: every object's box and class in both
// cameras every millisecond (so at every RGB frame and at any event time).
#include <cmath>
#include <random>

#include "engine/sim/scenarios.h"

namespace saccade::sim {

namespace {

class CarPark final : public Scenario {
 public:
  std::string name() const override { return "car-park"; }
  std::string description() const override {
    return "pedestrians, cyclists and cars moving at different depths past parked cars (paper 001); GT boxes and classes";
  }
  double default_duration_s() const override { return 10.0; }
  std::vector<ScenarioOption> options() const override {
    return {{"pedestrians", "4", "number of walking people"},
            {"cyclists", "2", "number of cyclists"},
            {"cars", "2", "number of moving cars"},
            {"parked", "4", "number of parked cars"}};
  }

  Result<ScenarioSpec> build(const ScenarioParams& p) const override {
    ScenarioSpec s;
    s.name = name();
    s.duration_s = p.duration_s > 0 ? p.duration_s : default_duration_s();
    const int n_ped = static_cast<int>(OptionNumber(p, "pedestrians", 4));
    const int n_cyc = static_cast<int>(OptionNumber(p, "cyclists", 2));
    const int n_car = static_cast<int>(OptionNumber(p, "cars", 2));
    const int n_park = static_cast<int>(OptionNumber(p, "parked", 4));
    if (n_ped < 0 || n_cyc < 0 || n_car < 0 || n_park < 0 || n_ped + n_cyc + n_car + n_park > 60)
      return Status::InvalidArgument("car-park object counts must be >= 0 and at most 60 in all");
    s.rig.event_camera = CameraWithFov(640, 480, 60);
    s.rig.rgb_camera = CameraWithFov(1280, 720, 65);
    s.rig.rgb_from_event.translation = Eigen::Vector3d(-0.08, 0, 0);
    s.rgb_fps = 30;
    const double height = 1.6;  // camera on a pole: the ground is 1.6 m below, pitched down 8 degrees
    const Eigen::Matrix3d pitch = Eigen::AngleAxisd(-8 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
    s.event_camera_motion = Static(Pose(Eigen::Vector3d::Zero(), pitch));

    std::mt19937 rng(p.seed * 104729u + 3u);
    std::uniform_real_distribution<double> U(0, 1);
    Scene& sc = s.scene;
    sc.objects.push_back(Ground(height, Patch(Noise(1.0, Rgb(0.3f, 0.3f, 0.31f), 0.3, p.seed),
                                              Stripes(2.6, Rgb(0.8f, 0.8f, 0.75f), Rgb(0.3f, 0.3f, 0.31f)), -20, -30, 20, -29.85)));
    sc.objects.push_back(Wall(Eigen::Vector3d(-40, height - 10, 45), Eigen::Vector3d::UnitX(), 80, 10,
                              Patch(Noise(2, Rgb(0.5f, 0.48f, 0.45f), 0.3, p.seed + 1),
                                    Checker(2.2, Rgb(0.3f, 0.33f, 0.4f), Rgb(0.6f, 0.58f, 0.55f)), 0, 2, 80, 8)));
    int track = 1;
    const auto crossing = [&](double depth, double speed, double width) {
      // Crosses the view from one side to the other within the sequence, at a random phase.
      const double span = 2 * depth * std::tan(35 * M_PI / 180) + width + 2;
      const double dir = U(rng) < 0.5 ? 1 : -1;
      const double x0 = -dir * span / 2 + dir * U(rng) * std::max(0.0, span - speed * s.duration_s);
      return ConstantVelocity(Pose(Eigen::Vector3d(x0, 0, 0)), Eigen::Vector3d(dir * speed, 0, 0));
    };
    for (int i = 0; i < n_park; ++i) {
      const double x = -9 + 18.0 * (i + 0.5) / std::max(1, n_park) + 0.6 * (U(rng) - 0.5);
      Object car = Car("parked", Eigen::Vector3d(x, height, 24 + 2 * U(rng)), 1.8, 1.45, 4.3,
                       Rgb(0.2f + 0.6f * static_cast<float>(U(rng)), 0.25f, 0.3f + 0.5f * static_cast<float>(U(rng))),
                       Static(Pose(Eigen::Vector3d::Zero())), track++);
      sc.objects.push_back(car);
    }
    for (int i = 0; i < n_car; ++i) {
      const double depth = 12 + 10 * U(rng), speed = 4 + 4 * U(rng);
      Object car = Car("car", Eigen::Vector3d(0, height, depth), 1.8, 1.5, 4.4,
                       Rgb(0.8f * static_cast<float>(U(rng)), 0.7f, 0.6f), crossing(depth, speed, 4.4), track++);
      // Driving across: the car's long axis along x.
      const Motion m = car.motion;
      car.motion = [m](double t) {
        MotionState st = m(t);
        st.world_from_body.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
        return st;
      };
      sc.objects.push_back(car);
    }
    const auto person = [&](const std::string& label, double depth, double speed, double w, double h, double l) {
      Object o;
      o.name = label;
      o.label = label;
      o.track_id = track++;
      o.shape = ShapeKind::kBox;
      o.size = Eigen::Vector3d(w / 2, h / 2, l / 2);
      const Rgb top(static_cast<float>(U(rng)), static_cast<float>(U(rng)), static_cast<float>(U(rng)));
      o.textures = {Clothing(top, Rgb(0.15f, 0.15f, 0.25f), h, p.seed + o.track_id)};
      const Motion m = crossing(depth, speed, w);
      const Eigen::Vector3d centre(0, height - h / 2, depth);
      o.motion = [m, centre](double t) {
        MotionState st = m(t);
        st.world_from_body.translation += centre;
        return st;
      };
      sc.objects.push_back(o);
    };
    for (int i = 0; i < n_ped; ++i) person("person", 6 + 14 * U(rng), 1.1 + 0.6 * U(rng), 0.5, 1.75, 0.3);
    for (int i = 0; i < n_cyc; ++i) person("cyclist", 8 + 12 * U(rng), 4 + 2 * U(rng), 0.6, 1.7, 1.7);
    return s;
  }
};

}  // namespace

std::unique_ptr<Scenario> MakeCarPark() { return std::make_unique<CarPark>(); }

}  // namespace saccade::sim
