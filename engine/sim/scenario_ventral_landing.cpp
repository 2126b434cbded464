// ventral-landing: a downward-looking 1280x720 event camera descends onto a
// textured ground plane (grass, gravel and soil patches at several scales), as
// in the ventral-landing divergence benchmarks (a Prophesee camera under a drone).
// The descent follows a prescribed divergence D(t) = v / h that ramps linearly
// from `divergence_start` to `divergence_end`, so h(t) = h0 exp(-integral of D)
// and v = D h; a horizontal drift proportional to the descent speed puts the
// focus of expansion off the image centre. Contrast thresholds, texture contrast
// and background activity are chosen so that a 0.5 s batch holds about 0.03-0.2
// events per pixel, the sparsity of real recordings of slow descents.
// Ground truth: gt/ttc.csv (TTC = h / v every ms), gt/divergence.csv (per 0.5 s
// batch: the divergence at the batch's midpoint) and gt/divergence_ms.csv.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "engine/sim/scenarios.h"

namespace saccade::sim {

namespace {

namespace fs = std::filesystem;

struct Descent {
  double h0, d0, d1, duration;
  Eigen::Vector3d drift;  // camera-frame velocity per unit descent speed: (foe_x / f, foe_y / f, 1)
  double D(double t) const { return d0 + (d1 - d0) * t / duration; }
  double dD() const { return (d1 - d0) / duration; }
  double Height(double t) const { return h0 * std::exp(-(d0 * t + 0.5 * dD() * t * t)); }
};

constexpr int64_t kBatchUs = 500000;

Status WriteDivergence(const Descent& d, const std::string& dir, SessionFile* session) {
  const fs::path gt = fs::path(dir) / "gt";
  fs::create_directories(gt);
  std::ofstream batches(gt / "divergence.csv"), per_ms(gt / "divergence_ms.csv");
  batches << "t0_us,t1_us,divergence_per_s\n" << std::setprecision(10);
  per_ms << "t_us,divergence_per_s\n" << std::setprecision(10);
  const int64_t end_us = std::llround(d.duration * 1e6);
  for (int64_t t0 = 0; t0 + kBatchUs <= end_us; t0 += kBatchUs)
    batches << t0 << ',' << t0 + kBatchUs << ',' << d.D((static_cast<double>(t0) + kBatchUs / 2.0) * 1e-6) << '\n';
  for (int64_t t = 0; t <= end_us; t += 1000) per_ms << t << ',' << d.D(static_cast<double>(t) * 1e-6) << '\n';
  if (!batches || !per_ms) return Status::IoError("writing " + (gt / "divergence.csv").string() + " failed");
  session->gt["divergence"] = "gt/divergence.csv";
  return Status::Ok();
}

class VentralLanding final : public Scenario {
 public:
  std::string name() const override { return "ventral-landing"; }
  std::string description() const override {
    return "downward camera descending onto textured ground, sparse events (divergence benchmarks); GT divergence "
           "per 0.5 s batch and TTC";
  }
  double default_duration_s() const override { return 10.0; }
  std::vector<ScenarioOption> options() const override {
    return {{"height_m", "8", "height above the ground at the start, m"},
            {"divergence_start", "0.02", "divergence v / h at the start, 1/s"},
            {"divergence_end", "0.15", "divergence at the end, 1/s (linear ramp)"},
            {"foe_dx_px", "-60", "focus of expansion right of the image centre, px (horizontal drift)"},
            {"foe_dy_px", "-150", "focus of expansion below the image centre, px"},
            {"hfov_deg", "70", "horizontal field of view, degrees"},
            {"texture_contrast", "0.3", "contrast of the ground texture (0 .. 1)"}};
  }

  Result<ScenarioSpec> build(const ScenarioParams& p) const override {
    ScenarioSpec s;
    s.name = name();
    s.duration_s = p.duration_s > 0 ? p.duration_s : default_duration_s();
    Descent d;
    d.h0 = OptionNumber(p, "height_m", 8);
    d.d0 = OptionNumber(p, "divergence_start", 0.02);
    d.d1 = OptionNumber(p, "divergence_end", 0.15);
    d.duration = s.duration_s;
    const double contrast = OptionNumber(p, "texture_contrast", 0.3);
    const double hfov = OptionNumber(p, "hfov_deg", 70);
    if (!(d.h0 > 0.5 && d.d0 > 0 && d.d1 > 0 && d.d0 <= 2 && d.d1 <= 2 && contrast > 0 && contrast <= 1 &&
          hfov > 10 && hfov < 150))
      return Status::InvalidArgument("ventral-landing needs height_m > 0.5, 0 < divergence_start, divergence_end <= 2, "
                                     "0 < texture_contrast <= 1 and 10 < hfov_deg < 150");
    if (d.Height(d.duration) < 0.2)
      return Status::InvalidArgument("ventral-landing: the camera would be below 0.2 m before the end; lower the "
                                     "divergence or shorten --duration-s");
    s.rig.event_camera = CameraWithFov(1280, 720, hfov);
    s.rig.rgb_camera = CameraWithFov(960, 540, hfov + 5);
    s.rig.rgb_from_event.translation = Eigen::Vector3d(-0.05, 0, 0);
    s.rgb = false;     // rgb=true adds 10 Hz frames
    s.rgb_fps = 10;
    const double f = s.rig.event_camera.fx();
    d.drift = Eigen::Vector3d(OptionNumber(p, "foe_dx_px", -60) / f, OptionNumber(p, "foe_dy_px", -150) / f, 1);

    // World: y down; the camera looks down (+y) with the image's "down" along +z.
    const Eigen::Matrix3d R = LookRotation(Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d dir = R * d.drift;  // world velocity per unit descent speed
    s.event_camera_motion = [d, R, dir](double t) {
      MotionState st;
      const double h = d.Height(t), D = d.D(t);
      const double fallen = d.h0 - h;  // along +y; the drift moves with it in proportion
      st.world_from_body = Pose(dir * fallen, R);
      st.velocity = dir * (D * h);
      st.acceleration = dir * ((d.dD() - D * D) * h);
      return st;
    };

    // Sparse real recordings: higher, mismatched thresholds and little background activity.
    s.events.threshold_pos = 0.25;
    s.events.threshold_neg = 0.25;
    s.events.threshold_sigma = 0.04;
    s.events.noise_rate_hz = 0.02;
    s.events.max_step_us = 10000;
    s.warmup_s = 1.0;  // the descent is under way when the recording starts

    const unsigned seed = p.seed;
    const auto c = [&](double k) { return contrast * k; };
    // Grass: fine green noise; gravel: finer grey noise; soil: brown, medium scale.
    TexturePtr grass = Noise(0.06, Rgb(0.22f, 0.36f, 0.16f), c(1.0), seed + 21);
    TexturePtr gravel = Noise(0.025, Rgb(0.48f, 0.47f, 0.44f), c(1.2), seed + 22);
    TexturePtr soil = Noise(0.3, Rgb(0.38f, 0.29f, 0.2f), c(0.8), seed + 23);
    TexturePtr patches = Blend(Noise(2.5, Rgb(0.5f, 0.5f, 0.5f), 0.8, seed + 24), grass, gravel, 0.5, 0.06);
    TexturePtr ground = Blend(Noise(6.0, Rgb(0.5f, 0.5f, 0.5f), 0.8, seed + 25), patches, soil, 0.62, 0.08);
    s.scene.objects.push_back(Ground(d.h0, ground));
    s.ttc_object = 0;   // TTC to the ground plane along the optical axis
    s.ttc_surface_z = 0;
    s.extras.push_back([d](const ScenarioSpec&, const std::string& dir, SessionFile* session, const Progress&) {
      return WriteDivergence(d, dir, session);
    });
    return s;
  }
};

}  // namespace

std::unique_ptr<Scenario> MakeVentralLanding() { return std::make_unique<VentralLanding>(); }

}  // namespace saccade::sim
