// drone-obstacle: paper 002's scenes. A ball (or bottle) thrown at 5-8 m/s
// crosses in front of, or flies towards, a drone that hovers or moves. A
// DAVIS346-like 346x260 event camera, a depth camera (45 Hz depth images, also
// 30 Hz RGB), an IMU at 200 Hz (gyro and accelerometer with noise and bias) and
// odometry at 15 Hz. Ground truth: the obstacle's box and 3-D position every ms.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>

#include "engine/io/png_writer.h"
#include "engine/io/sensors.h"
#include "engine/sim/scenarios.h"

namespace saccade::sim {

namespace {

namespace fs = std::filesystem;

class DroneObstacle final : public Scenario {
 public:
  std::string name() const override { return "drone-obstacle"; }
  std::string description() const override {
    return "a ball or bottle thrown at a hovering or moving drone (paper 002); events, depth, IMU, odometry, GT box "
           "and 3-D position";
  }
  double default_duration_s() const override { return 2.0; }
  std::vector<ScenarioOption> options() const override {
    return {{"moving", "false", "the drone flies forward at 1 m/s instead of hovering"},
            {"approach", "false", "the object flies towards the camera instead of crossing"},
            {"bottle", "false", "throw a bottle instead of a ball"},
            {"speed_mps", "6", "throw speed, m/s (paper 002: 5 - 8)"},
            {"throw_at_s", "0.5", "when the object enters, s"}};
  }

  Result<ScenarioSpec> build(const ScenarioParams& p) const override {
    ScenarioSpec s;
    s.name = name();
    s.duration_s = p.duration_s > 0 ? p.duration_s : default_duration_s();
    const bool moving = OptionBool(p, "moving", false), approach = OptionBool(p, "approach", false);
    const bool bottle = OptionBool(p, "bottle", false);
    const double speed = OptionNumber(p, "speed_mps", 6), t_throw = OptionNumber(p, "throw_at_s", 0.5);
    if (speed <= 0 || speed > 40 || t_throw < 0) return Status::InvalidArgument("drone-obstacle needs 0 < speed_mps <= 40, throw_at_s >= 0");
    s.rig.event_camera = CameraModel(346, 260, 255.0, 255.0, 172.5, 129.5);  // DAVIS346-like
    s.rig.rgb_camera = CameraWithFov(640, 480, 69);                          // the depth camera
    s.rig.rgb_from_event.translation = Eigen::Vector3d(-0.03, 0.02, 0);
    s.rgb_fps = 30;
    const RigidTransform start = Pose(Eigen::Vector3d(0, 0, 0));
    s.event_camera_motion = Hover(start, Eigen::Vector3d(0.02, 0.015, 0.02), 0.7,
                                  moving ? Eigen::Vector3d(0, 0, 1.0) : Eigen::Vector3d::Zero());

    Scene& sc = s.scene;
    sc.sky = Rgb(0.5f, 0.5f, 0.5f);
    sc.objects.push_back(Ground(1.5, Checker(0.6, Rgb(0.45f, 0.42f, 0.38f), Rgb(0.35f, 0.32f, 0.3f))));
    sc.objects.push_back(Wall(Eigen::Vector3d(-8, -3, 9), Eigen::Vector3d::UnitX(), 16, 4.5,
                              Noise(0.5, Rgb(0.6f, 0.58f, 0.55f), 0.35, p.seed)));
    sc.objects.push_back(Wall(Eigen::Vector3d(-4, -3, -2), Eigen::Vector3d::UnitZ(), 11, 4.5,
                              Noise(0.5, Rgb(0.55f, 0.55f, 0.6f), 0.35, p.seed + 1)));
    sc.objects.push_back(Wall(Eigen::Vector3d(4, -3, 9), -Eigen::Vector3d::UnitZ(), 11, 4.5,
                              Noise(0.5, Rgb(0.55f, 0.6f, 0.55f), 0.35, p.seed + 2)));
    const Eigen::Vector3d g(0, 9.81, 0);  // y is down
    Eigen::Vector3d p0, v0;
    if (approach) {
      p0 = Eigen::Vector3d(0.3, -0.3, 5.5);
      v0 = Eigen::Vector3d(-0.05, -0.5, -1.0).normalized() * speed;
    } else {
      p0 = Eigen::Vector3d(-2.2, -0.2, 2.5);
      v0 = Eigen::Vector3d(1.0, -0.25, 0.0).normalized() * speed;
    }
    Object ob;
    ob.name = bottle ? "bottle" : "ball";
    ob.label = ob.name;
    ob.track_id = 1;
    if (bottle) {
      ob.shape = ShapeKind::kBox;
      ob.size = Eigen::Vector3d(0.035, 0.12, 0.035);
      ob.textures = {Stripes(0.03, Rgb(0.2f, 0.5f, 0.85f), Rgb(0.9f, 0.9f, 0.9f))};
    } else {
      ob.shape = ShapeKind::kSphere;
      ob.size = Eigen::Vector3d(0.11, 0.11, 0.11);
      ob.textures = {Checker(0.06, Rgb(0.9f, 0.4f, 0.1f), Rgb(0.95f, 0.9f, 0.8f))};
    }
    ob.motion = Ballistic(p0, v0, g, t_throw, 6.0);
    const Motion thrown = ob.motion;
    // Before the throw the object waits out of sight, behind the camera.
    ob.motion = [thrown, t_throw](double t) {
      if (t >= t_throw) return thrown(t);
      MotionState st;
      st.world_from_body.translation = Eigen::Vector3d(0, -50, -50);
      return st;
    };
    s.ttc_object = static_cast<int>(sc.objects.size());
    s.ttc_surface_z = bottle ? 0.035 : 0.11;
    sc.objects.push_back(ob);

    const unsigned seed = p.seed;
    s.extras.push_back([seed](const ScenarioSpec& spec, const std::string& dir, SessionFile* session,
                              const Progress& progress) -> Status {
      return WriteDroneSensors(spec, seed, dir, session, progress);
    });
    return s;
  }

 private:
  static Status WriteDroneSensors(const ScenarioSpec& spec, unsigned seed, const std::string& dir,
                                  SessionFile* session, const Progress& progress) {
    std::mt19937 rng(seed * 31u + 5u);
    std::normal_distribution<double> n(0, 1);
    // IMU: body frame = event camera frame. Specific force = R^T (a - g_world); y is down, so g_world = (0, 9.81, 0).
    const Eigen::Vector3d g_world(0, 9.81, 0);
    const Eigen::Vector3d gyro_bias(0.002 * n(rng), 0.002 * n(rng), 0.002 * n(rng));
    const Eigen::Vector3d accel_bias(0.02 * n(rng), 0.02 * n(rng), 0.02 * n(rng));
    std::vector<io::ImuSample> imu;
    for (double t = 0; t <= spec.duration_s + 1e-9; t += 1.0 / 200) {
      const MotionState m = spec.event_camera_motion(t);
      const Eigen::Vector3d f = m.world_from_body.rotation.transpose() * (m.acceleration - g_world);
      io::ImuSample s;
      s.t_us = std::llround(t * 1e6);
      for (int k = 0; k < 3; ++k) {
        s.gyro_rad_s[k] = static_cast<float>(m.angular_velocity[k] + gyro_bias[k] + 0.003 * n(rng));
        s.accel_m_s2[k] = static_cast<float>(f[k] + accel_bias[k] + 0.03 * n(rng));
      }
      s.temperature_c = 35.0f;
      imu.push_back(s);
    }
    SACCADE_RETURN_IF_ERROR(io::WriteImuCsv((fs::path(dir) / "imu.csv").string(), imu));
    session->sources["imu"] = "imu.csv";
    std::vector<io::OdometrySample> odom;
    for (double t = 0; t <= spec.duration_s + 1e-9; t += 1.0 / 15) {
      const MotionState m = spec.event_camera_motion(t);
      io::OdometrySample o;
      o.t_us = std::llround(t * 1e6);
      o.position_m = m.world_from_body.translation + Eigen::Vector3d(0.005 * n(rng), 0.005 * n(rng), 0.005 * n(rng));
      o.orientation = Eigen::Quaterniond(m.world_from_body.rotation);
      o.velocity_m_s = m.velocity + Eigen::Vector3d(0.02 * n(rng), 0.02 * n(rng), 0.02 * n(rng));
      o.has_velocity = true;
      odom.push_back(o);
    }
    SACCADE_RETURN_IF_ERROR(io::WriteOdometryCsv((fs::path(dir) / "odometry.csv").string(), odom));
    session->sources["odometry"] = "odometry.csv";

    // Depth images from the depth camera, 16-bit millimetres, 45 Hz.
    const fs::path depth_dir = fs::path(dir) / "depth";
    fs::create_directories(depth_dir);
    std::ofstream list(depth_dir / "images.txt");
    list << "# t_s path (16-bit PNG, millimetres; 0 = no depth)\n";
    Renderer renderer(spec.rig.rgb_camera);
    cv::Mat depth, mm;
    const int frames = static_cast<int>(std::floor(spec.duration_s * 45 + 1e-9)) + 1;
    for (int k = 0; k < frames; ++k) {
      const double t = k / 45.0;
      RenderTargets out;
      out.depth = &depth;
      const RigidTransform cam = spec.event_camera_motion(t).world_from_body * spec.rig.rgb_from_event.inverse();
      renderer.render(spec.scene, t, cam, out);
      depth.convertTo(mm, CV_16U, 1000.0);
      char name[32];
      std::snprintf(name, sizeof(name), "depth_%06d.png", k);
      SACCADE_RETURN_IF_ERROR(io::WritePng((depth_dir / name).string(), mm));
      list << std::fixed << std::setprecision(6) << t << ' ' << name << '\n';
      if (!progress.report(0.5 * (k + 1) / frames, "rendering depth")) return Status::Cancelled();
    }
    session->sources["depth"] = "depth";

    // The obstacle's 3-D position every ms, in the world and the event camera frame.
    std::ofstream pos(fs::path(dir) / "gt" / "positions.csv");
    pos << "t_us,x_world,y_world,z_world,x_cam,y_cam,z_cam,visible\n" << std::setprecision(10);
    const Object& ob = spec.scene.objects[static_cast<size_t>(spec.ttc_object)];
    for (int k = 0; k * spec.gt_period_s <= spec.duration_s + 1e-9; ++k) {
      const double t = k * spec.gt_period_s;
      const Eigen::Vector3d w = ob.motion(t).world_from_body.translation;
      const Eigen::Vector3d c = spec.event_camera_motion(t).world_from_body.inverse().apply(w);
      cv::Rect2d box;
      const bool vis = ProjectObjectBox(ob, t, spec.event_camera_motion(t).world_from_body, spec.rig.event_camera, &box);
      pos << std::llround(t * 1e6) << ',' << w.x() << ',' << w.y() << ',' << w.z() << ',' << c.x() << ',' << c.y()
          << ',' << c.z() << ',' << (vis ? 1 : 0) << '\n';
    }
    if (!pos) return Status::IoError("writing gt/positions.csv failed");
    session->gt["positions"] = "gt/positions.csv";
    return Status::Ok();
  }
};

}  // namespace

std::unique_ptr<Scenario> MakeDroneObstacle() { return std::make_unique<DroneObstacle>(); }

}  // namespace saccade::sim
