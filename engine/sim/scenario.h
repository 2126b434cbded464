// Scenarios: complete synthetic sequences with ground truth, generated
// deterministically from a seed. Each scenario builds a ScenarioSpec (scene,
// rig, trajectories, what ground truth to write); Generate() renders it.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/progress.h"
#include "engine/core/rig.h"
#include "engine/session/session_file.h"
#include "engine/sim/event_simulator.h"
#include "engine/sim/scene.h"

namespace saccade::sim {

struct ScenarioParams {
  unsigned seed = 1;
  double duration_s = 0;                      // 0 = the scenario's default
  std::map<std::string, std::string> options;  // key=value from --option
};

struct ScenarioOption {
  std::string key, default_value, help;
  std::vector<std::string> choices = {};  // a word option: its values (else a number or a bool)
};

struct ScenarioSpec;
// Writes scenario-specific outputs (IMU, depth, odometry, calibration truth) into
// the sequence folder and registers them in the session.
using ExtraWriter = std::function<Status(const ScenarioSpec& spec, const std::string& dir, SessionFile* session,
                                         const Progress& progress)>;

struct ScenarioSpec {
  std::string name;
  Scene scene;
  Rig rig;
  Motion event_camera_motion;   // world_from_event_camera
  double duration_s = 1.0;
  // Simulated before t = 0 with its events dropped: every pixel's reference level has
  // settled when the recording starts, as for a camera that was already moving.
  double warmup_s = 0;
  EventSimOptions events;
  bool rgb = true;              // write RGB frames
  double rgb_fps = 20;
  double rgb_exposure_s = 0.005;
  int rgb_subframes = 2;        // renders averaged over the exposure (motion blur)
  double rgb_noise = 2.0;       // Gaussian noise, 8-bit levels
  double rgb_phase_s = 0;       // frame k is exposed around k / rgb_fps + rgb_phase_s
  // The RGB camera's clock runs this far behind the event camera's: frame timestamps
  // are written as (true time - offset), and rig.rgb_time_offset_us = offset.
  double rgb_clock_offset_s = 0;
  double gt_period_s = 0.001;   // boxes and TTC every ms
  int ttc_object = -1;          // object whose time to collision goes into gt/ttc.csv
  double ttc_surface_z = 0;     // offset of the object's facing surface from its origin along -z of the body
  nlohmann::json board;         // calibration board description (calibration-rig)
  std::vector<ExtraWriter> extras;
};

class Scenario {
 public:
  virtual ~Scenario() = default;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  virtual double default_duration_s() const = 0;
  virtual std::vector<ScenarioOption> options() const = 0;
  virtual Result<ScenarioSpec> build(const ScenarioParams& params) const = 0;
};

const std::vector<std::unique_ptr<Scenario>>& Scenarios();
const Scenario* FindScenario(const std::string& name);

// Options shared by every scenario: scale (resolution factor), rgb (true/false),
// and every EventSimOptions field by name (threshold_pos=0.2, noise_rate_hz=0, ...).
std::vector<ScenarioOption> CommonScenarioOptions();

// Reads option `key` of params (or its default) as a number / bool; unknown keys
// are reported by ValidateOptions.
double OptionNumber(const ScenarioParams& p, const std::string& key, double fallback);
bool OptionBool(const ScenarioParams& p, const std::string& key, bool fallback);
Status ValidateOptions(const Scenario& s, const ScenarioParams& p);
// Applies the common options (scale, rgb, event simulator fields) to a built spec.
Status ApplyCommonOptions(const ScenarioParams& p, ScenarioSpec* spec);

// The events file Generate writes into its folder (a native cache file).
inline constexpr const char* kEventsFile = "events.sxc";

// Renders the scenario into `dir`: events.sxc, frames/ + images.txt, rig.json,
// gt/boxes.csv, gt/ttc.csv, the extras, and session.saccade. Uses every core,
// reports progress, stops on cancel. Same seed and options -> same bytes.
Status Generate(const Scenario& scenario, const ScenarioParams& params, const std::string& dir,
                const Progress& progress);

// Makes sure `dir` holds the generated sequence (its session.saccade): generates it
// into a private temporary folder and renames that into place, unless `dir`
// already has one. Safe when several processes or threads ask for the same
// folder at once (the built-in demo of two workstations, tests in parallel):
// whoever finishes second keeps the first one's sequence and removes its own.
Status GenerateOnce(const Scenario& scenario, const ScenarioParams& params, const std::string& dir,
                    const Progress& progress);

}  // namespace saccade::sim
