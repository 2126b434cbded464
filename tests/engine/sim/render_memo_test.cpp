// Reused renders: a scene that stands still between renders (a blinking screen
// seen from a held pose) is cast once per look, and the events come out to the
// bit as when every render is cast anew.
#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include "engine/io/decode_sink.h"
#include "engine/sim/event_pixels.h"
#include "engine/sim/event_simulator.h"
#include "engine/sim/scene.h"

namespace saccade::sim {
namespace {

// A blinking board on a screen 0.5 m in front of the camera, a textured wall
// behind it; the camera holds still for 40 ms, then moves for 20 ms.
Scene BoardScene() {
  Scene scene;
  Object wall;
  wall.shape = ShapeKind::kPlane;
  wall.textures = {Noise(0.2, Rgb(0.5f, 0.5f, 0.5f), 0.4, 3)};
  wall.motion = Static(Pose(Eigen::Vector3d(0, 0, 2)));
  Object screen;
  screen.shape = ShapeKind::kRect;
  screen.size = Eigen::Vector3d(0.4, 0.3, 0);
  screen.textures = {BlinkingCheckerboard(5, 3, 0.05, 0.05, 0.01)};
  screen.motion = Static(Pose(Eigen::Vector3d(-0.2, -0.15, 0.5)));
  scene.objects = {wall, screen};
  return scene;
}

RigidTransform CameraAt(double t) {
  return Pose(Eigen::Vector3d(t > 0.04 ? 0.3 * (t - 0.04) : 0.0, 0, 0));
}

TEST(RenderMemoTest, KeysTellLooksApart) {
  const Scene scene = BoardScene();
  // Same pose, same phase of the blink (the board shown at 1 ms and 11 ms): one key.
  EXPECT_EQ(RenderKey(scene, 0.0021, CameraAt(0.0021)), RenderKey(scene, 0.0121, CameraAt(0.0121)));
  // White half of the blink, mid-switch, and a moved camera: other keys.
  EXPECT_NE(RenderKey(scene, 0.0021, CameraAt(0)), RenderKey(scene, 0.0071, CameraAt(0)));
  EXPECT_NE(RenderKey(scene, 0.0021, CameraAt(0)), RenderKey(scene, 0.0052, CameraAt(0)));
  EXPECT_NE(RenderKey(scene, 0.05, CameraAt(0.05)), RenderKey(scene, 0.0021, CameraAt(0.0021)));
}

TEST(RenderMemoTest, EventsAreTheSameWithReusedRenders) {
  const Scene scene = BoardScene();
  const CameraModel camera = CameraModel::Ideal(96, 64, 80);
  const auto run = [&](bool reuse, uint64_t* hits) {
    Renderer renderer(camera);
    RenderMemo memo;
    EventSimOptions o;
    o.noise_rate_hz = 1;
    o.tile_px = 0;  // whole frames, the renders a memo keeps
    EventSimulator sim(o, camera.width(), camera.height(), 7);
    io::MemorySink sink;
    const LuminanceFn render = [&](double t, cv::Mat* lum) {
      std::vector<double> key = RenderKey(scene, t, CameraAt(t));
      if (reuse && memo.find(key, lum)) return;
      RenderTargets out;
      out.luminance = lum;
      renderer.render(scene, t, CameraAt(t), out);
      if (reuse) memo.store(std::move(key), *lum);
    };
    EXPECT_TRUE(sim.run(render, 0.0, 0.06, &sink, Progress()).ok());
    *hits = memo.hits();
    return std::vector<Event>(sink.events.span().begin(), sink.events.span().end());
  };
  uint64_t hits_fresh = 0, hits_reused = 0;
  const std::vector<Event> fresh = run(false, &hits_fresh);
  const std::vector<Event> reused = run(true, &hits_reused);
  ASSERT_GT(fresh.size(), 1000u);
  EXPECT_EQ(reused, fresh);
  EXPECT_EQ(hits_fresh, 0u);
  EXPECT_GT(hits_reused, 20u);  // the held part: the board and the white screen, each cast once
}

TEST(RenderMemoTest, TheLeastRecentlyUsedLookMakesRoom) {
  RenderMemo memo(2);
  cv::Mat a(2, 2, CV_32F, cv::Scalar(1)), b(2, 2, CV_32F, cv::Scalar(2)), c(2, 2, CV_32F, cv::Scalar(3)), out;
  memo.store({1.0}, a);
  memo.store({2.0}, b);
  ASSERT_TRUE(memo.find({1.0}, &out));  // 1 is now the more recent
  memo.store({3.0}, c);                 // evicts 2
  EXPECT_FALSE(memo.find({2.0}, &out));
  ASSERT_TRUE(memo.find({3.0}, &out));
  EXPECT_EQ(out.at<float>(1, 1), 3.0f);
  ASSERT_TRUE(memo.find({1.0}, &out));
  EXPECT_EQ(out.at<float>(0, 0), 1.0f);
  EXPECT_EQ(memo.hits(), 3u);
  out.at<float>(0, 0) = 9;  // a copy: the stored look is not changed through it
  ASSERT_TRUE(memo.find({1.0}, &out));
  EXPECT_EQ(out.at<float>(0, 0), 1.0f);
}

// Stored without a copy: the image goes into the memo, and the caller gets back
// the buffer of the entry it replaced (none while the memo fills), unshared.
TEST(RenderMemoTest, AStoreBySwapHandsBackTheReplacedBuffer) {
  RenderMemo memo(2);
  cv::Mat a(2, 2, CV_32F, cv::Scalar(1)), b(2, 2, CV_32F, cv::Scalar(2)), c(2, 2, CV_32F, cv::Scalar(3));
  const float* b_data = b.ptr<float>();
  memo.store_swap({1.0}, &a);
  memo.store_swap({2.0}, &b);
  EXPECT_TRUE(a.empty());
  EXPECT_TRUE(b.empty());
  const cv::Mat* one = memo.lookup({1.0});  // 1 is now the more recent
  ASSERT_NE(one, nullptr);
  EXPECT_EQ(one->at<float>(1, 0), 1.0f);
  memo.store_swap({3.0}, &c);  // evicts 2, whose buffer comes back
  EXPECT_EQ(c.ptr<float>(), b_data);
  EXPECT_EQ(c.at<float>(0, 1), 2.0f);
  EXPECT_EQ(memo.lookup({2.0}), nullptr);
  c.setTo(7);  // the caller's buffer is its own now
  ASSERT_NE(memo.lookup({3.0}), nullptr);
  EXPECT_EQ(memo.lookup({3.0})->at<float>(0, 0), 3.0f);
  EXPECT_EQ(memo.lookup({1.0})->at<float>(0, 0), 1.0f);
  EXPECT_EQ(memo.hits(), 4u);
}

// The step's events in (time, row, column, polarity) order, through packed keys
// and, where an event does not fit one, through the comparison of fields.
TEST(SortEventsTest, PackedKeysGiveTheOrderOfTheFields) {
  std::vector<Event> ev;
  uint32_t r = 12345;
  const auto next = [&r] { return r = r * 1664525u + 1013904223u; };
  for (int i = 0; i < 5000; ++i)
    ev.emplace_back(1'000'000 + next() % 97, static_cast<uint16_t>(next() % 1280), static_cast<uint16_t>(next() % 4),
                    static_cast<int8_t>(next() % 2));
  const auto by_fields = [](std::vector<Event> v) {
    std::sort(v.begin(), v.end(), [](const Event& l, const Event& m) {
      return std::tie(l.t_us, l.y, l.x, l.polarity) < std::tie(m.t_us, m.y, m.x, m.polarity);
    });
    return v;
  };
  for (int variant = 0; variant < 5; ++variant) {
    std::vector<Event> v = ev;
    if (variant == 1) v[17].x = 8200;                   // wider than a key's 13 bits
    if (variant == 2) v[29].t_us = int64_t{1} << 50;    // a span longer than a key holds
    // Times over the most a key holds (every byte of the keys differs), and a few events
    // (sorted without passes over bytes).
    if (variant == 3)
      for (Event& e : v) e.t_us = static_cast<int64_t>((uint64_t{next()} << 32 | next()) >> 28);
    if (variant == 4) v.resize(40);
    const std::vector<Event> want = by_fields(v);
    SortEvents(&v);
    EXPECT_EQ(v, want) << variant;
  }
}

}  // namespace
}  // namespace saccade::sim
