#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <iomanip>
#include <sstream>

#include "engine/core/log.h"
#include "engine/core/parallel.h"
#include "engine/io/boxes.h"
#include "engine/io/native_cache.h"
#include "engine/io/png_writer.h"
#include "engine/sim/scenario.h"
#include "engine/sim/sensor_noise.h"

namespace saccade::sim {

namespace fs = std::filesystem;

namespace {

// Counts the events going to the cache writer, for the file's header; drops those
// of the warm-up (before t = 0; the simulator delivers them in time order).
class CountingSink final : public io::DecodeSink {
 public:
  explicit CountingSink(io::DecodeSink* next) : next_(next) {}
  Status on_events(const Event* e, size_t n) override {
    while (n > 0 && e->t_us < 0) ++e, --n;
    if (n && count == 0) t_first = e[0].t_us;
    for (size_t i = 0; i < n; ++i) on += e[i].polarity;
    if (n) t_last = e[n - 1].t_us;
    count += n;
    return next_->on_events(e, n);
  }
  uint64_t count = 0, on = 0;
  int64_t t_first = 0, t_last = 0;

 private:
  io::DecodeSink* next_;
};

RigidTransform EventCameraPose(const ScenarioSpec& s, double t) { return s.event_camera_motion(t).world_from_body; }
RigidTransform RgbCameraPose(const ScenarioSpec& s, double t) {
  return EventCameraPose(s, t) * s.rig.rgb_from_event.inverse();
}

Status WriteEvents(const ScenarioSpec& spec, unsigned seed, const std::string& dir, const Progress& progress) {
  const std::string path = (fs::path(dir) / kEventsFile).string();
  // Past the page cache: a generated sequence is read back later, if at all, and
  // its 16 bytes per event would otherwise be fresh pages to fill (docs/PERFORMANCE.md).
  auto writer = io::CacheWriter::Create(path, /*past_page_cache=*/true);
  if (!writer.ok()) return writer.status();
  CountingSink counter(writer->get());
  Renderer renderer(spec.rig.event_camera);
  EventSimulator sim(spec.events, spec.rig.event_camera.width(), spec.rig.event_camera.height(), seed);
  // Whole-frame renders are kept for reuse; with tiled steps, with their object
  // ids, which a later render of some tiles reads at the tiles' borders, and outlines.
  const bool tiled = spec.events.tile_px > 0;
  RenderMemo memo, memo_ids, memo_outline;
  cv::Mat ids;
  const TiledLuminanceFn render = [&](double t, const TileMask& due, cv::Mat* lum, cv::Mat* outline) {
    const RigidTransform pose = EventCameraPose(spec, t);
    const bool whole = due.all();
    std::vector<double> key;
    if (whole) {
      key = RenderKey(spec.scene, t, pose);
      if (memo.find(key, lum) && (!tiled || (memo_ids.find(key, &ids) && memo_outline.find(key, outline)))) return;
    }
    RenderTargets out;
    out.luminance = lum;
    if (tiled) out.object_id = &ids, out.silhouette = outline;
    out.tiles = whole ? nullptr : &due;
    renderer.render(spec.scene, t, pose, out);
    if (!whole) return;
    if (tiled) memo_ids.store(key, ids), memo_outline.store(key, *outline);
    memo.store(std::move(key), *lum);
  };
  SACCADE_RETURN_IF_ERROR(sim.run_tiles(render, -spec.warmup_s, spec.duration_s, &counter, progress));
  io::SourceInfo info;
  info.path = kEventsFile;
  info.format = "sim";
  info.width = spec.rig.event_camera.width();
  info.height = spec.rig.event_camera.height();
  info.event_count = counter.count;
  info.on_events = counter.on;
  info.t_first_us = counter.t_first;
  info.t_last_us = counter.t_last;
  info.metadata["scenario"] = spec.name;
  info.metadata["seed"] = std::to_string(seed);
  info.metadata["renders"] = std::to_string(sim.renders());
  info.metadata["renders_reused"] = std::to_string(memo.hits());
  if (spec.events.tile_px > 0) info.metadata["tile_renders"] = std::to_string(sim.tile_renders());
  info.streams.push_back(io::StreamInfo{"events", "events", counter.count, counter.t_first, counter.t_last});
  io::SourceIdentity id;  // a generated file has no source to follow
  id.decode_key = "generated";
  return (*writer)->finish(info, id);
}

Status WriteFrames(const ScenarioSpec& spec, unsigned seed, const std::string& dir, const Progress& progress) {
  const fs::path frames = fs::path(dir) / "frames";
  fs::create_directories(frames);
  Renderer renderer(spec.rig.rgb_camera);
  RenderMemo memo(2);
  const int n = static_cast<int>(std::floor(spec.duration_s * spec.rgb_fps + 1e-9)) + 1;
  std::ofstream list(frames / "images.txt");
  if (!list) return Status::IoError("cannot create " + (frames / "images.txt").string());
  list << "# t_s path (timestamp: middle of the exposure)\n";
  // PNG encoding runs on its own thread, one frame behind the rendering, so that
  // it fills the cores while the next frame's serial parts run.
  std::future<Status> pending;
  const auto wait_pending = [&]() -> Status { return pending.valid() ? pending.get() : Status::Ok(); };
  cv::Mat acc, rgb;
  const int subframes = std::max(1, spec.rgb_subframes);
  // Past the page cache, as the events: a sequence's frames are read later, if at
  // all. With sensor noise of half a level or more no two rows repeat, and Huffman
  // codes alone make the smaller file, in less than half a matcher's time.
  io::PngOptions png;
  png.past_page_cache = true;
  png.literals_only = spec.rgb_noise >= 0.5;
  for (int k = 0; k < n; ++k) {
    const double t = k / spec.rgb_fps + spec.rgb_phase_s;
    if (t > spec.duration_s) break;
    for (int s = 0; s < subframes; ++s) {
      const double ts = t + spec.rgb_exposure_s * ((s + 0.5) / subframes - 0.5);
      const RigidTransform pose = RgbCameraPose(spec, ts);
      std::vector<double> key = RenderKey(spec.scene, ts, pose);
      // A render the memo holds is read where it is; a new one goes into the
      // memo as it is, and the buffer it replaces takes the next render.
      const cv::Mat* kept = memo.lookup(key);
      if (!kept) {
        RenderTargets o;
        o.rgb = &rgb;
        renderer.render(spec.scene, ts, pose, o);
      }
      const cv::Mat& image = kept ? *kept : rgb;
      // The first render is the sum so far, and with one subframe the mean (0 + x and
      // x / 1, but for the sign of a zero, which the encoding's clamp does not see); the
      // last is added and the sum divided in one pass.
      if (s == 0)
        image.copyTo(acc);
      else if (s + 1 < subframes)
        acc += image;
      else
        MeanOfSubframes(&acc, image, subframes);
      if (!kept) memo.store_swap(std::move(key), &rgb);
    }
    const cv::Mat out8 = EncodeRgbFrame(acc, static_cast<float>(spec.rgb_noise), seed, static_cast<unsigned>(k));
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06d.png", k);
    SACCADE_RETURN_IF_ERROR(wait_pending());
    const std::string path = (frames / name).string();
    pending = std::async(std::launch::async,
                         [path, out8, png]() { return io::WritePng(path, out8, png); });
    list << std::fixed << std::setprecision(6) << t - spec.rgb_clock_offset_s << " " << name << "\n";
    if (!progress.report(static_cast<double>(k + 1) / n, "rendering RGB frames")) {
      (void)wait_pending();
      return Status::Cancelled();
    }
  }
  SACCADE_RETURN_IF_ERROR(wait_pending());
  return list ? Status::Ok() : Status::IoError("writing images.txt failed");
}

Status WriteGroundTruth(const ScenarioSpec& spec, const std::string& dir, SessionFile* session) {
  const fs::path gt = fs::path(dir) / "gt";
  fs::create_directories(gt);
  const int steps = static_cast<int>(std::floor(spec.duration_s / spec.gt_period_s + 1e-9));
  // Each GT time on its own (in parallel), then in time order.
  std::vector<std::vector<io::Box>> per_step(static_cast<size_t>(steps) + 1);
  ParallelFor(per_step.size(), [&](size_t k0, size_t k1) {
    for (size_t k = k0; k < k1; ++k) {
      const double t = static_cast<double>(k) * spec.gt_period_s;
      for (size_t i = 0; i < spec.scene.objects.size(); ++i) {
        const Object& ob = spec.scene.objects[i];
        if (ob.label.empty()) continue;
        for (int cam = 0; cam < 2; ++cam) {
          const RigidTransform pose = cam == 0 ? EventCameraPose(spec, t) : RgbCameraPose(spec, t);
          const CameraModel& model = cam == 0 ? spec.rig.event_camera : spec.rig.rgb_camera;
          cv::Rect2d b;
          if (!ProjectObjectBox(ob, t, pose, model, &b)) continue;
          io::Box box;
          box.t_us = std::llround(t * 1e6);
          box.track_id = ob.track_id;
          box.label = ob.label;
          box.x = b.x, box.y = b.y, box.w = b.width, box.h = b.height;
          box.camera = cam == 0 ? "event" : "rgb";
          // Rounded so that the file does not change with the last bits of the ray casts.
          box.visibility = std::round(ObjectVisibility(spec.scene, i, t, pose, model, b) * 1000.0) / 1000.0;
          per_step[k].push_back(box);
        }
      }
    }
  });
  std::vector<io::Box> boxes;
  for (auto& v : per_step) boxes.insert(boxes.end(), v.begin(), v.end());
  SACCADE_RETURN_IF_ERROR(io::WriteBoxesCsv((gt / "boxes.csv").string(), boxes));
  session->gt["boxes"] = "gt/boxes.csv";
  if (spec.ttc_object >= 0) {
    std::ofstream f(gt / "ttc.csv");
    f << "t_us,ttc_s,distance_m,closing_speed_mps\n" << std::setprecision(10);
    const Object& ob = spec.scene.objects[static_cast<size_t>(spec.ttc_object)];
    for (int k = 0; k <= steps; ++k) {
      const double t = k * spec.gt_period_s;
      const MotionState cam = spec.event_camera_motion(t), obj = ob.motion(t);
      // Distance along the camera's optical axis to the object's facing surface.
      const Eigen::Vector3d axis = cam.world_from_body.rotation.col(2);
      const double dist = axis.dot(obj.world_from_body.translation - cam.world_from_body.translation) - spec.ttc_surface_z;
      const double closing = axis.dot(cam.velocity - obj.velocity);
      f << std::llround(t * 1e6) << ',';
      if (closing > 1e-9) f << dist / closing;
      else f << "inf";
      f << ',' << dist << ',' << closing << '\n';
    }
    if (!f) return Status::IoError("writing gt/ttc.csv failed");
    session->gt["ttc"] = "gt/ttc.csv";
  }
  return Status::Ok();
}

// One progress bar for two jobs running at the same time: the weighted sum of
// their fractions, reported by whichever thread moved; cancelling one cancels both.
class TwoPartProgress {
 public:
  TwoPartProgress(Progress out, double first_weight) : out_(std::move(out)), w_(first_weight) {}
  Progress first() { return part(0); }
  Progress second() { return part(1); }
  void cancel() { out_.cancel(); }

 private:
  Progress part(int k) {
    return Progress([this, k](double f, const std::string& stage) {
      std::lock_guard<std::mutex> lock(m_);
      done_[k] = f;
      return out_.report(w_ * done_[0] + (1 - w_) * done_[1], stage);
    });
  }
  Progress out_;
  double w_;
  std::mutex m_;
  double done_[2] = {0, 0};
};

}  // namespace

Status Generate(const Scenario& scenario, const ScenarioParams& params, const std::string& dir,
                const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(ValidateOptions(scenario, params));
  auto spec = scenario.build(params);
  if (!spec.ok()) return spec.status();
  SACCADE_RETURN_IF_ERROR(ApplyCommonOptions(params, &spec.value()));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError("cannot create " + dir + ": " + ec.message());

  SessionFile session;
  session.sources["events"] = kEventsFile;
  session.rig = "rig.json";
  nlohmann::json opts = params.options;
  session.scenario = {{"name", scenario.name()}, {"seed", params.seed}, {"duration_s", spec->duration_s},
                      {"options", opts}};
  session.board = spec->board;
  SACCADE_RETURN_IF_ERROR(WriteRigJson((fs::path(dir) / "rig.json").string(), spec->rig));

  // Events and RGB frames are independent: the frames are made on a second thread
  // at the same time, so that each fills the cores while the other is in a serial
  // part (sorting a step's events, encoding a PNG). Their progress is one bar.
  const double w_events = spec->rgb ? 0.7 : 0.95;
  TwoPartProgress parts(progress.sub(0.0, 0.95), w_events / 0.95);
  std::future<Status> frames;
  if (spec->rgb)
    frames = std::async(std::launch::async, [&] {
      Status st = WriteFrames(*spec, params.seed, dir, parts.second());
      if (!st.ok()) parts.cancel();
      return st;
    });
  const Status events = WriteEvents(*spec, params.seed, dir, parts.first());
  if (!events.ok()) parts.cancel();
  const Status frames_status = frames.valid() ? frames.get() : Status::Ok();
  // The failure that stopped the other job is the one to report, not its "cancelled".
  if (events.code() == StatusCode::kCancelled && !frames_status.ok()) return frames_status;
  SACCADE_RETURN_IF_ERROR(events);
  SACCADE_RETURN_IF_ERROR(frames_status);
  if (spec->rgb) session.sources["frames"] = "frames";
  SACCADE_RETURN_IF_ERROR(WriteGroundTruth(*spec, dir, &session));
  for (const auto& extra : spec->extras) SACCADE_RETURN_IF_ERROR(extra(*spec, dir, &session, progress.sub(0.95, 1.0)));
  SACCADE_RETURN_IF_ERROR(WriteSessionFile((fs::path(dir) / "session.saccade").string(), session));
  progress.report(1.0, "done");
  return Status::Ok();
}

Status GenerateOnce(const Scenario& scenario, const ScenarioParams& params, const std::string& dir,
                    const Progress& progress) {
  namespace fs = std::filesystem;
  const fs::path session = fs::path(dir) / "session.saccade";
  if (fs::exists(session)) return Status::Ok();
  LogInfo("generating {} into {}", scenario.name(), dir);
  static std::atomic<unsigned> serial{0};
  const std::string tmp = dir + ".partial." + std::to_string(::getpid()) + "." + std::to_string(serial++);
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (const Status st = Generate(scenario, params, tmp, progress); !st.ok()) {
    fs::remove_all(tmp, ec);
    return st;
  }
  // A folder without a session is what a crashed run left: replace it.
  if (fs::exists(dir) && !fs::exists(session)) fs::remove_all(dir, ec);
  fs::rename(tmp, dir, ec);
  if (ec) {
    fs::remove_all(tmp, ec);
    if (fs::exists(session)) return Status::Ok();  // another run finished first
    return Status::IoError("cannot move the generated sequence into " + dir);
  }
  return Status::Ok();
}

}  // namespace saccade::sim
