#include "engine/sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "engine/sim/scenarios.h"

namespace saccade::sim {
namespace {

TEST(TextureTest, FilteredCheckerStaysInRangeAndAveragesOut) {
  const TexturePtr c = Checker(1.0, Rgb(1, 1, 1), Rgb(0, 0, 0));
  double sum = 0;
  int n = 0;
  for (double u = -3.3; u < 3.3; u += 0.013)
    for (double v = -2.1; v < 2.1; v += 0.017) {
      for (double fp : {0.0, 0.05, 0.5, 1.7, 5.0}) {
        const float x = c->at(u, v, fp, 0)[0];
        ASSERT_GE(x, -1e-6f);
        ASSERT_LE(x, 1.0f + 1e-6f);
      }
      sum += c->at(u, v, 3.0, 0)[0];
      ++n;
    }
  // Footprints larger than the cells see the average grey.
  EXPECT_NEAR(sum / n, 0.5, 0.02);
  // Sharp in the middle of a cell.
  EXPECT_NEAR(c->at(0.5, 0.5, 0.01, 0)[0], 1.0f, 1e-6);
  EXPECT_NEAR(c->at(1.5, 0.5, 0.01, 0)[0], 0.0f, 1e-6);
}

TEST(TextureTest, ManyPointsAtOnceAreAtToTheBit) {
  const TexturePtr noise = Noise(0.7, Rgb(0.5f, 0.4f, 0.3f), 0.4, 9);
  const std::vector<TexturePtr> textures = {
      noise, Road(3.5, 4), Checker(0.3, Rgb(1, 1, 1), Rgb(0, 0, 0)), CarRear(1.8, 1.5, Rgb(0.7f, 0.7f, 0.7f)),
      Clothing(Rgb(0.2f, 0.3f, 0.8f), Rgb(0.3f, 0.3f, 0.3f), 1.7, 2), BlinkingCheckerboard(9, 6, 0.03, 0.02, 0.01),
      Patch(noise, Checker(1.8, Rgb(0.2f, 0.3f, 0.4f), Rgb(0.6f, 0.6f, 0.5f)), 0, 1.0, 1e4, 5.0)};
  // Points across every octave's band limit (footprints from 0 to beyond the
  // coarsest scale), negative and far coordinates (the lattice hash), runs
  // that enter and leave the patch, and runs along an image row, whose eight
  // neighbours lie in one or two lattice cells (or more, at small scales).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-40, 40), logfp(-9, 1.5);
  std::vector<double> u, v, fp;
  for (int k = 0; k < 3000; ++k) {
    u.push_back(k % 500 == 0 ? 3.7e7 : coord(rng));
    v.push_back(k < 1500 ? 0.002 * k : coord(rng));
    fp.push_back(k % 97 == 0 ? 0.0 : std::exp(logfp(rng)));
  }
  for (int k = 0; k < 3000; ++k) {
    u.push_back(-2.9 + 0.0031 * k);
    v.push_back(1.3 - 0.0007 * k);
    fp.push_back(k % 50 == 0 ? 0.0 : 0.002 + 0.0001 * (k % 7));
  }
  for (size_t i = 0; i < textures.size(); ++i) {
    std::vector<Rgb> many(u.size());
    textures[i]->at_many(u.data(), v.data(), fp.data(), u.size(), 0.004, many.data());
    for (size_t k = 0; k < u.size(); ++k) {
      const Rgb one = textures[i]->at(u[k], v[k], fp[k], 0.004);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(std::memcmp(&many[k][c], &one[c], sizeof(float)), 0) << i << " " << k;
    }
  }
}

TEST(TextureTest, BlinkingBoardAlternatesWithThePeriod) {
  const TexturePtr b = BlinkingCheckerboard(4, 3, 0.1, 0.1, 0.01, 0.001);
  // Inside a black cell (0, 0): black while the board shows, white half a period later.
  EXPECT_LT(b->at(0.15, 0.15, 0.001, 0.003)[0], 0.2f);
  EXPECT_GT(b->at(0.15, 0.15, 0.001, 0.008)[0], 0.8f);
  EXPECT_LT(b->at(0.15, 0.15, 0.001, 0.013)[0], 0.2f);
}

TEST(SceneTest, ProjectedBoxesEncloseTheRenderedPixels) {
  Scene scene;
  scene.objects.push_back(Ground(1.5, Checker(0.5, Rgb(0.6f, 0.6f, 0.6f), Rgb(0.3f, 0.3f, 0.3f))));
  Object box;
  box.shape = ShapeKind::kBox;
  box.size = Eigen::Vector3d(0.4, 0.3, 0.5);
  box.textures = {Uniform(Rgb(0.9f, 0.2f, 0.2f))};
  box.motion = ConstantVelocity(Pose(Eigen::Vector3d(-0.5, 0.2, 5.0),
                                     Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix()),
                                Eigen::Vector3d(0.8, 0, -1.0));
  box.label = "box";
  scene.objects.push_back(box);
  Object ball;
  ball.shape = ShapeKind::kSphere;
  ball.size = Eigen::Vector3d::Constant(0.3);
  ball.textures = {Uniform(Rgb(0.2f, 0.9f, 0.2f))};
  ball.motion = Static(Pose(Eigen::Vector3d(1.0, -0.3, 4.0)));
  ball.label = "ball";
  scene.objects.push_back(ball);
  // A distorted camera: boxes must still enclose the pixels.
  const CameraModel cam(320, 240, 250, 250, 160.5, 119.5, DistortionModel::kRadTan, {-0.2, 0.05, 0.001, 0.0, 0.0});
  Renderer r(cam);
  for (double t : {0.0, 0.5, 1.0}) {
    cv::Mat ids;
    RenderTargets out;
    out.object_id = &ids;
    r.render(scene, t, Pose(Eigen::Vector3d::Zero()), out);
    for (int id : {1, 2}) {
      int x0 = 1e9, y0 = 1e9, x1 = -1, y1 = -1;
      for (int y = 0; y < ids.rows; ++y)
        for (int x = 0; x < ids.cols; ++x)
          if (ids.at<int16_t>(y, x) == id) x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
      ASSERT_GE(x1, 0) << "object " << id << " not rendered at t=" << t;
      cv::Rect2d b;
      ASSERT_TRUE(ProjectObjectBox(scene.objects[id], t, Pose(Eigen::Vector3d::Zero()), cam, &b));
      EXPECT_LE(b.x, x0 + 0.01) << id << " t=" << t;
      EXPECT_LE(b.y, y0 + 0.01) << id << " t=" << t;
      EXPECT_GE(b.x + b.width, x1 - 0.01) << id << " t=" << t;
      EXPECT_GE(b.y + b.height, y1 - 0.01) << id << " t=" << t;
      // And is tight: within 2 px of the pixels.
      EXPECT_LT(x0 - b.x, 2.0);
      EXPECT_LT(b.x + b.width - x1, 2.0);
    }
  }
}

TEST(SceneTest, VisibilityIsTheShareOfTheSilhouetteInFront) {
  // A 2 m square rect at 10 m, and a second one at 5 m covering its left half
  // exactly (1 m wide at half the distance covers 2 m at 10 m, half of it: 1 m).
  Scene scene;
  Object back;
  back.shape = ShapeKind::kRect;
  back.size = Eigen::Vector3d(2, 2, 0);
  back.textures = {Uniform(Rgb(0.5f, 0.5f, 0.5f))};
  back.motion = Static(Pose(Eigen::Vector3d(-1, -1, 10)));
  back.label = "back";
  scene.objects.push_back(back);
  const CameraModel cam(400, 400, 400, 400, 199.5, 199.5);
  cv::Rect2d box;
  ASSERT_TRUE(ProjectObjectBox(scene.objects[0], 0, Pose(Eigen::Vector3d::Zero()), cam, &box));
  EXPECT_DOUBLE_EQ(ObjectVisibility(scene, 0, 0, Pose(Eigen::Vector3d::Zero()), cam, box), 1.0);
  Object front = back;
  front.label = "front";
  front.size = Eigen::Vector3d(0.5, 1, 0);
  front.motion = Static(Pose(Eigen::Vector3d(-0.5, -0.5, 5)));
  scene.objects.push_back(front);
  EXPECT_NEAR(ObjectVisibility(scene, 0, 0, Pose(Eigen::Vector3d::Zero()), cam, box), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(ObjectVisibility(scene, 1, 0, Pose(Eigen::Vector3d::Zero()), cam, box), 1.0);
  // Fully behind a larger one: hidden.
  scene.objects[1].size = Eigen::Vector3d(3, 3, 0);
  scene.objects[1].motion = Static(Pose(Eigen::Vector3d(-1.5, -1.5, 5)));
  EXPECT_DOUBLE_EQ(ObjectVisibility(scene, 0, 0, Pose(Eigen::Vector3d::Zero()), cam, box), 0.0);
}

TEST(MotionTest, BrakingAndSliderProfilesAreConsistent) {
  const Motion m = BrakeToStop(Pose(Eigen::Vector3d::Zero()), Eigen::Vector3d::UnitZ(), 8, 2, 4);
  EXPECT_NEAR(m(1.0).world_from_body.translation.z(), 8.0, 1e-12);
  EXPECT_NEAR(m(3.0).velocity.z(), 4.0, 1e-12);
  EXPECT_NEAR(m(10.0).world_from_body.translation.z(), 16 + 8, 1e-9);  // 8 m/s x 2 s + v^2 / 2a
  const Motion s = SliderProfile(Pose(Eigen::Vector3d::Zero()), Eigen::Vector3d::UnitZ(), 1.0, 4.0, 0.9, 0.1);
  EXPECT_NEAR(s(5.0).world_from_body.translation.z(), 0.9, 1e-12);
  EXPECT_NEAR(s(0.6).velocity.z(), 1.0, 1e-12);
  // Velocity is the derivative of position.
  for (double t : {0.12, 0.5, 0.95}) {
    const double num = (s(t + 1e-6).world_from_body.translation.z() - s(t - 1e-6).world_from_body.translation.z()) / 2e-6;
    EXPECT_NEAR(s(t).velocity.z(), num, 1e-5);
  }
}

}  // namespace
}  // namespace saccade::sim
