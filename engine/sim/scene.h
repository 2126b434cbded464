// A scene of textured planes, boxes and spheres moving rigidly over time, and
// the exact ray caster that renders it for any CameraModel (distortion included).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/core/camera_model.h"
#include "engine/sim/motion.h"
#include "engine/sim/texture.h"
#include "engine/sim/tile_mask.h"

namespace saccade::sim {

enum class ShapeKind {
  kPlane,   // infinite plane z = 0 of the body frame, (u, v) = (x, y)
  kRect,    // rectangle [0, size.x] x [0, size.y] in z = 0, front face towards -z
  kBox,     // box of half extents size centred at the body origin
  kSphere,  // sphere of radius size.x at the body origin
};

struct Object {
  std::string name;
  ShapeKind shape = ShapeKind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  // Box faces, in order -x, +x, -y, +y, -z, +z; fewer entries repeat the last.
  std::vector<TexturePtr> textures;
  Motion motion;
  std::string label;       // class for ground-truth boxes ("car", "person", "ball"); "" = no box
  int track_id = -1;
};

struct Scene {
  std::vector<Object> objects;
  Rgb sky{0.55f, 0.62f, 0.72f};     // rays that hit nothing
  Eigen::Vector3d light_dir{-0.3, -1.0, -0.4};  // towards the light, world frame
  double ambient = 0.7;             // share of light that does not depend on orientation
};

// Per-pixel outputs of one render. Any pointer may be null to skip it.
struct RenderTargets {
  cv::Mat* rgb = nullptr;        // CV_32FC3, linear reflectance x shading
  cv::Mat* luminance = nullptr;  // CV_32FC1
  cv::Mat* object_id = nullptr;  // CV_16SC1, index into Scene::objects, -1 = sky
  cv::Mat* depth = nullptr;      // CV_32FC1, metres along the optical axis (0 = sky)
  cv::Mat* silhouette = nullptr; // CV_8UC1, 1 where a pixel is on an outline (its sub-pixel rays averaged)
  // When set, only the pixels of its due tiles are cast and written; the targets
  // keep the other pixels. Needs `object_id` holding the ids of the last render of
  // every other tile: a due pixel on a tile's border is a silhouette against them.
  const TileMask* tiles = nullptr;
};

// Casts one ray per pixel centre. Rays are computed once from the camera model.
struct RenderScratch;

class Renderer {
 public:
  explicit Renderer(const CameraModel& camera);
  ~Renderer();
  const CameraModel& camera() const { return camera_; }

  // Renders `scene` at time t seen from the camera at `world_from_camera`. Uses
  // every core; deterministic.
  void render(const Scene& scene, double t_s, const RigidTransform& world_from_camera, RenderTargets out) const;

 private:
  CameraModel camera_;
  // Unit directions in the camera frame, row-major, one array per coordinate (so a
  // row's conversion to double vectorises).
  std::vector<float> ray_x_, ray_y_, ray_z_;
  float pixel_angle_ = 0;              // radians per pixel near the centre
  // The same rays tile by tile, for renders of some tiles: each tile's x, y and z as
  // size x size blocks, one after the other (partial tiles padded), so that a tile is
  // cast as one run of rays read in place, not 16 pieces of rows gathered from as many
  // pages of the row-major arrays.
  const float* tile_rays(int size) const;
  mutable std::mutex tile_rays_mutex_;
  mutable int tile_rays_size_ = 0;
  mutable std::vector<float> tile_rays_;
  // The per-pixel buffer of one render, kept for the next (a fresh one costs page
  // faults each time); a render that finds it taken uses its own.
  mutable std::mutex scratch_mutex_;
  std::unique_ptr<RenderScratch> scratch_;
};

// Everything a render of `scene` at t from `world_from_camera` depends on: the
// camera's pose, every object's pose and its textures' state (Texture::append_state).
// Two renders with equal keys are equal to the bit.
std::vector<double> RenderKey(const Scene& scene, double t_s, const RigidTransform& world_from_camera);

// The last few renders of a Renderer with their keys, so that a scene that
// stands still (a rig held at a pose, a screen that is either white or a board)
// is not cast again. Outputs are exactly those of rendering anew.
class RenderMemo {
 public:
  explicit RenderMemo(size_t capacity = 4) : capacity_(capacity) {}
  // Copies the render stored under `key` into *out; false when there is none.
  bool find(const std::vector<double>& key, cv::Mat* out);
  // The render stored under `key` (valid until the next store), or nullptr.
  const cv::Mat* lookup(const std::vector<double>& key);
  void store(std::vector<double> key, const cv::Mat& image);
  // Stores *image under `key` without a copy: *image gets the buffer of the entry
  // it replaces (empty while the memo fills), for the next render to reuse.
  void store_swap(std::vector<double> key, cv::Mat* image);
  uint64_t hits() const { return hits_; }

 private:
  struct Entry {
    std::vector<double> key;
    cv::Mat image;
    uint64_t used = 0;
  };
  Entry* slot();  // a new entry, or the least recently used one
  size_t capacity_;
  std::vector<Entry> entries_;
  uint64_t clock_ = 0, hits_ = 0;
};

// Pixel-space box of an object (amodal: occlusion ignored), from its silhouette
// points projected through the camera; clipped to the image. False if it is not
// in front of the camera or not in the image.
bool ProjectObjectBox(const Object& object, double t_s, const RigidTransform& world_from_camera,
                      const CameraModel& camera, cv::Rect2d* box);

// The share of the object's silhouette that the camera sees (MOTChallenge's
// visibility): rays on a grid x grid lattice over its projected box, among those
// that meet the object, the fraction for which it is the nearest thing. 1 when
// nothing is in front of it, 0 when it is hidden (or meets no ray).
double ObjectVisibility(const Scene& scene, size_t object, double t_s, const RigidTransform& world_from_camera,
                        const CameraModel& camera, const cv::Rect2d& box, int grid = 12);

double Luminance(const Rgb& c);

}  // namespace saccade::sim
