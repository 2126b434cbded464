// Renders of some tiles and the event simulator's tiled steps against whole
// frames: the same pixels, the same events where the image moves, and still
// tiles left alone until they change.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>

#include "engine/io/decode_sink.h"
#include "engine/sim/event_simulator.h"
#include "engine/sim/scenarios.h"
#include "engine/sim/scene.h"

namespace saccade::sim {
namespace {

// A checkered ground and a box driving across it, seen from a still camera.
Scene DrivingBox() {
  Scene scene;
  scene.objects.push_back(Ground(1.5, Checker(0.5, Rgb(0.6f, 0.6f, 0.6f), Rgb(0.3f, 0.3f, 0.3f))));
  Object box;
  box.shape = ShapeKind::kBox;
  box.size = Eigen::Vector3d(0.4, 0.3, 0.5);
  box.textures = {Noise(0.2, Rgb(0.8f, 0.3f, 0.2f), 0.5, 4)};
  box.motion = ConstantVelocity(Pose(Eigen::Vector3d(-0.8, 0.2, 5.0)), Eigen::Vector3d(1.5, 0, 0));
  scene.objects.push_back(box);
  return scene;
}

bool SameBits(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// Tiles cut short at the right and bottom edges (90 x 60 in tiles of 16) read their rays
// from the padded tile table as the whole frame reads them from the image's.
TEST(TileRenderTest, PartialEdgeTilesAreCastAsInAWholeFrame) {
  const Scene scene = DrivingBox();
  const CameraModel cam = CameraModel::Ideal(90, 60, 75);
  Renderer r(cam);
  const RigidTransform pose = Pose(Eigen::Vector3d::Zero());
  cv::Mat lum_whole, ids_whole;
  r.render(scene, 0.1, pose, RenderTargets{nullptr, &lum_whole, &ids_whole});
  for (const int size : {16, 7}) {
    TileMask all(90, 60, size);
    all.set_all(true);
    cv::Mat lum(60, 90, CV_32FC1, cv::Scalar(0)), ids(60, 90, CV_16SC1, cv::Scalar(0));
    RenderTargets tiled{nullptr, &lum, &ids};
    tiled.tiles = &all;
    r.render(scene, 0.1, pose, tiled);
    EXPECT_TRUE(SameBits(lum, lum_whole)) << size;
    EXPECT_TRUE(SameBits(ids, ids_whole)) << size;
  }
}

TEST(TileRenderTest, SomeTilesAreCastAsInAWholeFrameAndTheOthersKept) {
  const Scene scene = DrivingBox();
  const CameraModel cam = CameraModel::Ideal(96, 64, 80);
  Renderer r(cam);
  const RigidTransform pose = Pose(Eigen::Vector3d::Zero());
  cv::Mat lum0, ids0, lum1, ids1, edge1;
  RenderTargets whole0{nullptr, &lum0, &ids0};
  r.render(scene, 0.0, pose, whole0);
  RenderTargets whole1{nullptr, &lum1, &ids1};
  whole1.silhouette = &edge1;
  r.render(scene, 0.2, pose, whole1);

  // Every tile due: the whole frame, to the bit.
  TileMask all(96, 64, 16);
  all.set_all(true);
  cv::Mat lum = lum0.clone(), ids = ids0.clone();
  RenderTargets tiled{nullptr, &lum, &ids};
  tiled.tiles = &all;
  r.render(scene, 0.2, pose, tiled);
  EXPECT_TRUE(SameBits(lum, lum1));
  EXPECT_TRUE(SameBits(ids, ids1));

  // Half the tiles over the render at t = 0: they hold t = 0.2's pixels away from
  // their borders (where an outline meets another tile's older ids), the rest t = 0's.
  TileMask some(96, 64, 16);
  for (size_t k = 0; k < some.tiles(); ++k) some.due[k] = static_cast<uint8_t>(k % 2);
  lum = lum0.clone(), ids = ids0.clone();
  tiled.tiles = &some;
  r.render(scene, 0.2, pose, tiled);
  int cast = 0, kept = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      const bool border = x % 16 == 0 || x % 16 == 15 || y % 16 == 0 || y % 16 == 15;
      if (!some.at(x, y)) {
        ASSERT_EQ(lum.at<float>(y, x), lum0.at<float>(y, x)) << x << "," << y;
        ASSERT_EQ(ids.at<int16_t>(y, x), ids0.at<int16_t>(y, x));
        ++kept;
      } else if (!border) {
        ASSERT_EQ(lum.at<float>(y, x), lum1.at<float>(y, x)) << x << "," << y;
        ++cast;
      }
    }
  EXPECT_EQ(kept, 96 * 64 / 2);
  EXPECT_EQ(cast, 96 * 64 / 2 / 256 * 196);

  // The outline mask marks exactly the pixels with a neighbour on another object.
  int outline = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      const int16_t id = ids1.at<int16_t>(y, x);
      bool differs = false;
      for (const auto& [dx, dy] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx >= 0 && nx < 96 && ny >= 0 && ny < 64) differs |= ids1.at<int16_t>(ny, nx) != id;
      }
      ASSERT_EQ(edge1.at<uint8_t>(y, x), differs ? 1 : 0) << x << "," << y;
      outline += differs;
    }
  EXPECT_GT(outline, 40);
}

EventSimOptions Quiet(int tile_px) {
  EventSimOptions o;
  o.noise_rate_hz = 0;
  o.refractory_us = 0;
  o.tile_px = tile_px;
  return o;
}

// Log contrast `amplitude` sine grating moving right at `speed` px/s over the
// columns x < moving_width; the rest of the image holds `still` (which may change with t).
TiledLuminanceFn HalfGrating(int w, int h, int moving_width, std::function<double(double)> still,
                             std::vector<int>* renders_of_tile = nullptr) {
  return [=](double t, const TileMask& due, cv::Mat* m, cv::Mat*) {
    m->create(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m->at<float>(y, x) = x < moving_width
                                 ? static_cast<float>(0.3 * std::exp(0.6 * std::sin(2 * M_PI * (x - 40.0 * t) / 16.0)))
                                 : static_cast<float>(still(t));
    if (renders_of_tile)
      for (size_t k = 0; k < due.tiles(); ++k) (*renders_of_tile)[k] += due.due[k];
  };
}

TEST(TiledStepsTest, AMovingGratingGivesTheEventsOfWholeFrameSteps) {
  const auto run = [](int tile_px, io::MemorySink* sink) {
    EventSimulator sim(Quiet(tile_px), 64, 32, 11);
    EXPECT_TRUE(sim.run_tiles(HalfGrating(64, 32, 64, [](double) { return 0.3; }), 0.0, 0.2, sink, Progress()).ok());
  };
  io::MemorySink whole, tiled;
  run(0, &whole);
  run(16, &tiled);
  ASSERT_GT(whole.events.size(), 5000u);
  EXPECT_NEAR(static_cast<double>(tiled.events.size()) / whole.events.size(), 1.0, 0.03);
  // Held until every tile has passed them, the events still come in time order.
  int64_t last = INT64_MIN;
  for (const Event& e : tiled.events.span()) {
    ASSERT_GE(e.t_us, last);
    last = e.t_us;
  }
}

TEST(TiledStepsTest, StillTilesWaitForTheirLongestStep) {
  const int w = 64, h = 32;
  TileMask grid(w, h, 16);
  std::vector<int> renders(grid.tiles(), 0);
  EventSimOptions o = Quiet(16);
  o.tile_max_step_us = 40000;
  EventSimulator sim(o, w, h, 12);
  io::MemorySink sink;
  ASSERT_TRUE(sim.run_tiles(HalfGrating(w, h, 32, [](double) { return 0.3; }, &renders), 0.0, 0.2, &sink,
                            Progress())
                  .ok());
  for (size_t k = 0; k < grid.tiles(); ++k) {
    if (k % grid.cols < 2) {
      // The grating moves 40 px/s: half a pixel per 12.5 ms at most between renders.
      EXPECT_GE(renders[k], 16) << k;
    } else {
      // The first render, then one every 40 ms less a step at most (35-40 ms), the last.
      EXPECT_GE(renders[k], 1 + 200 / 40) << k;
      EXPECT_LE(renders[k], 1 + 6 + 1) << k;
    }
  }
  EXPECT_EQ(sim.tile_renders(), static_cast<uint64_t>(std::accumulate(renders.begin(), renders.end(), 0)));
  for (const Event& e : sink.events.span()) EXPECT_LT(e.x, 32);
}

TEST(TiledStepsTest, AStepInAStillTileIsTimedAsFinelyAsWithWholeFrameSteps) {
  // The still half brightens at once at t = 23.4 ms, while its tiles wait up to 50 ms.
  const double t_step = 0.0234;
  const auto still = [t_step](double t) { return t < t_step ? 0.1 : 0.6; };
  for (int tile_px : {0, 16}) {
    EventSimulator sim(Quiet(tile_px), 64, 32, 13);
    io::MemorySink sink;
    ASSERT_TRUE(sim.run_tiles(HalfGrating(64, 32, 32, still), 0.0, 0.1, &sink, Progress()).ok());
    std::vector<int> per_pixel(64 * 32, 0);
    for (const Event& e : sink.events.span()) {
      if (e.x < 32) continue;
      EXPECT_EQ(e.polarity, 1);
      EXPECT_NEAR(e.t_us * 1e-6, t_step, 40e-6) << "tile_px " << tile_px;
      ++per_pixel[e.y * 64 + e.x];
    }
    // Each pixel of the step: as many events as thresholds in its log change.
    const double dl = std::log(0.62) - std::log(0.12);
    for (int y = 0; y < 32; ++y)
      for (int x = 32; x < 64; ++x)
        ASSERT_EQ(per_pixel[y * 64 + x], static_cast<int>(std::floor(dl / sim.thresholds_pos().at<float>(y, x) + 1e-5)))
            << x << "," << y << " tile_px " << tile_px;
  }
}

TEST(TextureTest, NoiseHasNoStepWhereAnOctaveFadesOut) {
  // Footprints swept across every octave's band limit: the colour changes smoothly.
  const TexturePtr noise = Noise(0.8, Rgb(0.5f, 0.5f, 0.5f), 0.6, 5);
  for (const auto& [u, v] : {std::pair{0.37, 1.91}, {-4.2, 0.55}, {12.6, -7.3}, {0.05, 0.05}}) {
    float largest = 0;
    Rgb prev = noise->at(u, v, 0.01, 0);
    for (int k = 1; k <= 4000; ++k) {
      const Rgb c = noise->at(u, v, 0.01 + 1.2 * k / 4000.0, 0);
      largest = std::max(largest, std::abs(c[0] - prev[0]));
      prev = c;
    }
    EXPECT_LT(largest, 0.004f) << u << "," << v;
  }
}

}  // namespace
}  // namespace saccade::sim
