#include "engine/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/core/parallel.h"
#include "engine/core/prefetch.h"
#include "engine/sim/ray_cast.h"

namespace saccade::sim {

double Luminance(const Rgb& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

// One ray's colour, object (-1: sky) and depth.
struct RenderSample {
  Rgb color;
  int16_t id;
  float depth;
};

struct RenderScratch {
  std::vector<int16_t> ids;  // each pixel's object, where the caller asks for none
};

Renderer::Renderer(const CameraModel& camera) : camera_(camera), scratch_(std::make_unique<RenderScratch>()) {
  const size_t pixels = static_cast<size_t>(camera.width()) * camera.height();
  for (auto* a : {&ray_x_, &ray_y_, &ray_z_}) a->resize(pixels);
  for (int v = 0; v < camera.height(); ++v)
    for (int u = 0; u < camera.width(); ++u) {
      const Eigen::Vector3f ray = camera.unproject(Eigen::Vector2d(u, v)).cast<float>();
      const size_t k = static_cast<size_t>(v) * camera.width() + u;
      ray_x_[k] = ray.x(), ray_y_[k] = ray.y(), ray_z_[k] = ray.z();
    }
  pixel_angle_ = static_cast<float>(1.0 / std::max(camera.fx(), camera.fy()));
}

Renderer::~Renderer() = default;

const float* Renderer::tile_rays(int size) const {
  std::lock_guard<std::mutex> lock(tile_rays_mutex_);
  if (tile_rays_size_ != size) {
    const int W = camera_.width(), H = camera_.height();
    const int cols = (W + size - 1) / size, rows = (H + size - 1) / size;
    const size_t block = static_cast<size_t>(size) * size;
    tile_rays_.assign(static_cast<size_t>(cols) * rows * 3 * block, 0.0f);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const size_t from = static_cast<size_t>(v) * W + u;
        float* to = &tile_rays_[(static_cast<size_t>(v / size) * cols + u / size) * 3 * block +
                                static_cast<size_t>(v % size) * size + u % size];
        to[0] = ray_x_[from], to[block] = ray_y_[from], to[2 * block] = ray_z_[from];
      }
    tile_rays_size_ = size;
  }
  return tile_rays_.data();
}

namespace {

struct Surface {
  const Texture* texture = nullptr;
  double u = 0, v = 0, footprint = 0;
  float shading = 1;
  float depth = 0;
};

// A run of a row's rays that show one texture.
struct TextureRun {
  size_t begin, end;
  const Texture* texture;
};

// A row's surfaces, structure of arrays, for the textures' at_many.
struct ShadeBuffers {
  std::vector<TextureRun> runs;  // in order, each as long as it can be
  std::vector<double> u, v, footprint;
  std::vector<float> shading;
  std::vector<Rgb> colour;
  std::vector<uint8_t> down;  // PlaneRun's side, BoxRun's face
  void resize(size_t n) {
    runs.clear();
    down.resize(n);
    for (auto* a : {&u, &v, &footprint}) a->resize(n);
    shading.resize(n);
    colour.resize(n);
  }
  // Rays [begin, end) show `texture`.
  void add_run(size_t begin, size_t end, const Texture* texture) {
    if (!runs.empty() && runs.back().end == begin && runs.back().texture == texture)
      runs.back().end = end;
    else
      runs.push_back(TextureRun{begin, end, texture});
  }
};

// A thread's row buffers for one pass, kept from one render to the next:
// allocating and zero-filling them for every run of rows cost more than the
// rows' sky. One per pass, so each keeps its length.
struct RowScratch {
  RowCast row;
  ShadeBuffers buffers;
  std::vector<RenderSample> samples;
  std::vector<uint8_t> on_edge;
  std::vector<int> edges;
  std::vector<std::pair<int, int>> spans;       // a row's runs of due pixels, [begin, end)
  std::vector<std::pair<int, int>> next_spans;  // the next row's
};

RowScratch& ThreadRowScratch(int pass) {
  static thread_local RowScratch scratch[2];
  return scratch[pass];
}

// The end of the run of rays from k on that met the object ray k met, four rays a
// step (runs are often a row long).
size_t RunEnd(const int64_t* object, size_t k, size_t n) {
  const int64_t id = object[k];
  size_t e = k + 1;
  while (e + 4 <= n && ((object[e] ^ id) | (object[e + 1] ^ id) | (object[e + 2] ^ id) | (object[e + 3] ^ id)) == 0)
    e += 4;
  while (e < n && object[e] == id) ++e;
  return e;
}

// The pixels [b, e) of a row of object ids whose neighbour left, right, above or
// below sees another object (a neighbour past the image's edge is the pixel
// itself), appended to `edges`.
void SilhouettePixels(const int16_t* __restrict line, const int16_t* __restrict above,
                      const int16_t* __restrict below, int w, int b, int e, uint8_t* __restrict flags,
                      std::vector<int>* edges) {
  const auto edge_at = [&](int u) {
    const int16_t id = line[u], left = u > 0 ? line[u - 1] : id, right = u + 1 < w ? line[u + 1] : id;
    return static_cast<uint8_t>((left != id) | (right != id) | (above[u] != id) | (below[u] != id));
  };
  const int in0 = std::max(b, 1), in1 = std::min(e, w - 1);
  for (int u = b; u < std::min(e, in0); ++u) flags[u] = edge_at(u);
  for (int u = in0; u < in1; ++u) {  // the same test, in a loop the compiler vectorises
    const int16_t id = line[u];
    flags[u] = static_cast<uint8_t>((line[u - 1] != id) | (line[u + 1] != id) | (above[u] != id) | (below[u] != id));
  }
  for (int u = std::max(in1, b); u < e; ++u) flags[u] = edge_at(u);
  int u = b;
  for (; u + 8 <= e; u += 8) {  // most of a row is no edge: eight flags at a time
    uint64_t eight;
    std::memcpy(&eight, flags + u, sizeof eight);
    if (!eight) continue;
    for (int k = 0; k < 8; ++k)
      if (flags[u + k]) edges->push_back(u + k);
  }
  for (; u < e; ++u)
    if (flags[u]) edges->push_back(u);
}

// The runs of row v's pixels that lie in due tiles (neighbouring tiles merged).
void DueSpans(const TileMask& tiles, int v, int width, std::vector<std::pair<int, int>>* spans) {
  spans->clear();
  const uint8_t* due = &tiles.due[static_cast<size_t>(v / tiles.size) * tiles.cols];
  for (int c = 0; c < tiles.cols; ++c) {
    if (!due[c]) continue;
    const int b = c * tiles.size, e = std::min(width, b + tiles.size);
    if (!spans->empty() && spans->back().second == b)
      spans->back().second = e;
    else
      spans->emplace_back(b, e);
  }
}

}  // namespace

void Renderer::render(const Scene& scene, double t, const RigidTransform& world_from_camera, RenderTargets out) const {
  const int W = camera_.width(), H = camera_.height();
  if (out.rgb) out.rgb->create(H, W, CV_32FC3);
  if (out.luminance) out.luminance->create(H, W, CV_32FC1);
  if (out.object_id) out.object_id->create(H, W, CV_16SC1);
  if (out.depth) out.depth->create(H, W, CV_32FC1);
  if (out.silhouette) out.silhouette->create(H, W, CV_8UC1);

  const PosedScene ps = PoseScene(scene, t, world_from_camera);
  const Eigen::Vector3d light = scene.light_dir.normalized();

  // Depth along the optical axis of a hit at distance t on the ray (0 when no depth is asked for).
  const auto depth_of = [&](double t_hit, const Eigen::Vector3d& ray_c) {
    return out.depth ? static_cast<float>(t_hit * ray_c.z() / ray_c.norm()) : 0.0f;
  };
  // The shading of a face whose world normal is n_world.
  const auto shading_of = [&](const Eigen::Vector3d& n_world) {
    return static_cast<float>(scene.ambient + (1 - scene.ambient) * std::max(0.0, Dot(n_world, light)));
  };
  // What a ray's hit (`hit` is Cast's for it) shows: texture, point, footprint,
  // shading, depth. Planes and boxes are finished a run at a time (PlaneRun,
  // BoxRun); this is for the rest (spheres), whose normal differs from ray to ray.
  const auto surface = [&](const Hit& hit, const Eigen::Vector3d& ray_c, const Eigen::Vector3d& d_world) -> Surface {
    const Object& ob = scene.objects[hit.object];
    const Eigen::Vector3d n_world = Rotate(ps.posed[hit.object].world_from_body_r, hit.normal_body);
    const double cos_view = std::max(0.05, std::abs(Dot(n_world, d_world)));
    const size_t ti = std::min(static_cast<size_t>(hit.face), ob.textures.size() - 1);
    Surface s;
    s.texture = ob.textures[ti].get();
    s.u = hit.u, s.v = hit.v;
    s.footprint = hit.t * pixel_angle_ / cos_view;
    s.shading = shading_of(n_world);
    s.depth = depth_of(hit.t, ray_c);
    return s;
  };
  // The samples of the rays in `row` (set by the caller): CastRow finds each ray's
  // nearest object and RowCast::hit its surface point, and each run of rays
  // showing one texture is coloured by one call (the textures' at_many).
  const auto shade_row = [&](RowCast& row, ShadeBuffers& b, RenderSample* samples) {
    const size_t n = row.size();
    CastRow(scene, ps, &row);
    b.resize(n);
    for (size_t k = 0; k < n;) {
      if (row.object[k] < 0) {
        samples[k++] = RenderSample{scene.sky, -1, 0.0f};
        continue;
      }
      const int object = static_cast<int>(row.object[k]);
      const Object& ob = scene.objects[object];
      if (ob.shape == ShapeKind::kPlane || ob.shape == ShapeKind::kRect || ob.shape == ShapeKind::kBox) {
        // A run of rays on one plane or box: finished together, each side's or face's
        // normal and shading computed once.
        const size_t e = RunEnd(row.object.data(), k, n);
        if (ob.shape == ShapeKind::kBox) {
          Eigen::Vector3d normals[6];
          BoxNormals(ps.posed[object], normals);
          BoxRun(ps, object, ob.size, normals, row, k, e, pixel_angle_, b.u.data(), b.v.data(), b.footprint.data(),
                 b.down.data());
          float shading[6];
          for (int f = 0; f < 6; ++f) shading[f] = shading_of(normals[f]);
          const size_t last_texture = ob.textures.size() - 1;
          for (size_t j = k; j < e; ++j) {
            const uint8_t f = b.down[j];
            b.add_run(j, j + 1, ob.textures[std::min(static_cast<size_t>(f), last_texture)].get());
            b.shading[j] = shading[f];
          }
        } else {
          // The side each ray sees picks the shading.
          PlaneRun(ps, object, row, k, e, pixel_angle_, b.u.data(), b.v.data(), b.footprint.data(), b.down.data());
          const PlaneNormals normals(ps.posed[object]);
          const float down = shading_of(normals.down), up = shading_of(normals.up);
          b.add_run(k, e, ob.textures.front().get());
          for (size_t j = k; j < e; ++j) b.shading[j] = b.down[j] ? down : up;
        }
        for (size_t j = k; j < e; ++j) {
          samples[j].id = static_cast<int16_t>(object);
          samples[j].depth = depth_of(row.t[j], row.ray(j));
        }
        k = e;
        continue;
      }
      const Eigen::Vector3d ray_c = row.ray(k), d_world(row.wx[k], row.wy[k], row.wz[k]);
      const Surface s = surface(row.hit(scene, ps, k), ray_c, d_world);
      b.add_run(k, k + 1, s.texture);
      b.u[k] = s.u, b.v[k] = s.v, b.footprint[k] = s.footprint, b.shading[k] = s.shading;
      samples[k].id = static_cast<int16_t>(object);
      samples[k].depth = s.depth;
      ++k;
    }
    for (const TextureRun& r : b.runs) {
      r.texture->at_many(&b.u[r.begin], &b.v[r.begin], &b.footprint[r.begin], r.end - r.begin, t, &b.colour[r.begin]);
      for (size_t k = r.begin; k < r.end; ++k) samples[k].color = b.colour[k] * b.shading[k];
    }
  };

  const auto row_targets = [&](int v) {
    struct {
      cv::Vec3f* rgb;
      float* luminance;
      float* depth;
    } r{out.rgb ? out.rgb->ptr<cv::Vec3f>(v) : nullptr, out.luminance ? out.luminance->ptr<float>(v) : nullptr,
        out.depth ? out.depth->ptr<float>(v) : nullptr};
    return r;
  };
  const auto luminance_of = [](const Rgb& c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; };

  // Pass 1: one ray per pixel centre, a row (or a due tile) at a time, written to the
  // targets; each pixel's object goes to an id image for pass 2. Rows cost unevenly (sky
  // against textured road), so threads take small runs of rows in turn.
  constexpr size_t kRows = 8;
  std::unique_lock<std::mutex> own(scratch_mutex_, std::try_to_lock);
  RenderScratch spare;
  std::vector<int16_t>& id_scratch = (own.owns_lock() ? *scratch_ : spare).ids;
  if (!out.object_id) id_scratch.resize(static_cast<size_t>(W) * H);  // every id is written below
  // Without the other tiles' ids, or with a grid of another image: the whole frame.
  if (out.tiles && (!out.object_id || out.tiles->size <= 0 || out.tiles->cols != (W + out.tiles->size - 1) / out.tiles->size ||
                    out.tiles->rows != (H + out.tiles->size - 1) / out.tiles->size))
    out.tiles = nullptr;
  const auto id_row = [&](size_t v) {
    return out.object_id ? out.object_id->ptr<int16_t>(static_cast<int>(v)) : id_scratch.data() + v * W;
  };
  // A render of a few tiles is cast on this thread: handing it to the pool costs more.
  const bool few_tiles = out.tiles && out.tiles->count() <= 4;
  // Samples to the targets: pixels [b, e) of row v.
  const auto write_samples = [&](size_t v, int b, int e, const RenderSample* sample) {
    const auto target = row_targets(static_cast<int>(v));
    int16_t* id = id_row(v);
    if (out.silhouette) {
      uint8_t* outline = out.silhouette->ptr<uint8_t>(static_cast<int>(v));
      std::fill(outline + b, outline + e, uint8_t{0});
    }
    for (int u = b; u < e; ++u, ++sample) {
      if (target.rgb) target.rgb[u] = sample->color;
      if (target.luminance) target.luminance[u] = luminance_of(sample->color);
      if (target.depth) target.depth[u] = sample->depth;
      id[u] = sample->id;
    }
  };
  if (out.tiles) {
    // With tiles, tile by tile: a tile's rays are cast together, read where they lie in
    // the tile-major table (a whole tile) or gathered row by row (a tile cut short at the
    // image's edge). Each ray's result does not depend on the others cast with it.
    const int S = out.tiles->size;
    const size_t block = static_cast<size_t>(S) * S;
    const float* const table = tile_rays(S);
    std::vector<size_t> due_tiles;
    for (size_t k = 0; k < out.tiles->tiles(); ++k)
      if (out.tiles->due[k]) due_tiles.push_back(k);
    // The next tile's targets, asked for while a tile is cast (its rays lie together in
    // the table; asking for them as well made no difference).
    const auto fetch = [&](size_t k) {
      const TileRect r = out.tiles->rect(k, W, H);
      for (int y = r.y0; y < r.y1; ++y) {
        PrefetchPixels(id_row(static_cast<size_t>(y)), r.x0, r.x1, true);
        if (out.luminance) PrefetchPixels(out.luminance->ptr<float>(y), r.x0, r.x1, true);
      }
    };
    const size_t tile_chunk = few_tiles ? std::max<size_t>(due_tiles.size(), 1) : 2;
    ParallelForChunks(due_tiles.size(), tile_chunk, [&](size_t i0, size_t i1) {
      RowScratch& scratch = ThreadRowScratch(0);
      RowCast& row = scratch.row;
      std::vector<RenderSample>& samples = scratch.samples;
      for (size_t i = i0; i < i1; ++i) {
        if (i + 1 < i1) fetch(due_tiles[i + 1]);
        const size_t k = due_tiles[i];
        const auto [x0, y0, x1, y1] = out.tiles->rect(k, W, H);
        const int w = x1 - x0, h = y1 - y0;
        const float* x = table + k * 3 * block;
        if (w == S && h == S) {
          row.set_rays(x, x + block, x + 2 * block, block);
        } else {
          row.resize(static_cast<size_t>(w) * h);
          for (int y = 0; y < h; ++y) {
            const size_t at = static_cast<size_t>(y) * S;
            row.set_rays_at(static_cast<size_t>(y) * w, x + at, x + block + at, x + 2 * block + at,
                            static_cast<size_t>(w));
          }
        }
        samples.resize(row.size());
        shade_row(row, scratch.buffers, samples.data());
        for (int y = 0; y < h; ++y)
          write_samples(static_cast<size_t>(y0 + y), x0, x1,
                        samples.data() + static_cast<size_t>(y) * w);
      }
    });
  } else {
    ParallelForChunks(static_cast<size_t>(H), kRows, [&](size_t r0, size_t r1) {
      RowScratch& scratch = ThreadRowScratch(0);
      RowCast& row = scratch.row;
      std::vector<RenderSample>& samples = scratch.samples;
      for (size_t v = r0; v < r1; ++v) {
        row.set_rays(&ray_x_[v * W], &ray_y_[v * W], &ray_z_[v * W], static_cast<size_t>(W));
        samples.resize(row.size());
        shade_row(row, scratch.buffers, samples.data());
        write_samples(v, 0, W, samples.data());
      }
    });
  }

  // Pass 2 visits, with tiles, only the rows that cross a due tile.
  std::vector<size_t> due_rows;
  if (out.tiles)
    for (int ty = 0; ty < out.tiles->rows; ++ty) {
      const auto first = out.tiles->due.begin() + static_cast<std::ptrdiff_t>(ty) * out.tiles->cols;
      if (std::find(first, first + out.tiles->cols, uint8_t{1}) == first + out.tiles->cols)
        continue;
      for (int v = ty * out.tiles->size; v < std::min(H, (ty + 1) * out.tiles->size); ++v)
        due_rows.push_back(static_cast<size_t>(v));
    }
  const size_t rows = out.tiles ? due_rows.size() : static_cast<size_t>(H);
  const size_t chunk = few_tiles ? std::max<size_t>(rows, 1) : kRows;
  const auto row_at = [&](size_t i) { return out.tiles ? due_rows[i] : i; };
  // With tiles, row i's due spans in s.spans (of a thread's rows [r0, r1)), found a row
  // ahead: the next row's go to s.next_spans, and fetch(v, b, e) asks for its memory
  // while row i is worked on. The runs lie scattered over full-image targets, where the
  // hardware prefetcher does not look ahead.
  const auto due_spans_ahead = [&](RowScratch& s, size_t i, size_t r0, size_t r1,
                                   const auto& fetch) {
    if (i == r0) DueSpans(*out.tiles, static_cast<int>(row_at(i)), W, &s.next_spans);
    std::swap(s.spans, s.next_spans);
    if (i + 1 == r1) return;
    const size_t v = row_at(i + 1);
    DueSpans(*out.tiles, static_cast<int>(v), W, &s.next_spans);
    for (const auto& [b, e] : s.next_spans) fetch(v, b, e);
  };

  // Pass 2: pixels on a silhouette (a neighbour sees another object) average 4
  // sub-pixel rays, as a real pixel integrates light over its area; this keeps
  // moving outlines from jumping by a whole contrast step. A row's sub-pixel
  // rays are shaded together; the pixel keeps its centre's object and depth.
  ParallelForChunks(rows, chunk, [&](size_t r0, size_t r1) {
    RowScratch& scratch = ThreadRowScratch(1);
    RowCast& row = scratch.row;
    ShadeBuffers& buffers = scratch.buffers;
    std::vector<uint8_t>& on_edge = scratch.on_edge;
    on_edge.resize(static_cast<size_t>(W));
    std::vector<int>& edges = scratch.edges;
    std::vector<RenderSample>& sub_samples = scratch.samples;
    std::vector<std::pair<int, int>>& spans = scratch.spans;
    // The ids of the row ahead and of the row below it.
    const auto fetch = [&](size_t v, int b, int e) {
      PrefetchPixels(id_row(v), b, e);
      if (v + 1 < static_cast<size_t>(H)) PrefetchPixels(id_row(v + 1), b, e);
    };
    for (size_t i = r0; i < r1; ++i) {
      const size_t v = row_at(i);
      const int16_t* line = id_row(v);
      // A row's neighbours (the pixel itself past the image's edges, which never differs).
      const int16_t* above = v > 0 ? id_row(v - 1) : line;
      const int16_t* below = v + 1 < static_cast<size_t>(H) ? id_row(v + 1) : line;
      edges.clear();
      if (out.tiles) {
        due_spans_ahead(scratch, i, r0, r1, fetch);
        for (const auto& [b, e] : spans) SilhouettePixels(line, above, below, W, b, e, on_edge.data(), &edges);
      } else {
        SilhouettePixels(line, above, below, W, 0, W, on_edge.data(), &edges);
      }
      if (edges.empty()) continue;
      row.resize(4 * edges.size());
      for (size_t e = 0; e < edges.size(); ++e)
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector2d sub(edges[e] + ((k & 1) ? 0.25 : -0.25), static_cast<double>(v) + ((k & 2) ? 0.25 : -0.25));
          row.set_ray(4 * e + k, camera_.unproject(sub));
        }
      sub_samples.resize(row.size());
      shade_row(row, buffers, sub_samples.data());
      const auto target = row_targets(static_cast<int>(v));
      for (size_t e = 0; e < edges.size(); ++e) {
        Rgb color(0, 0, 0);
        for (int k = 0; k < 4; ++k) color += sub_samples[4 * e + k].color * 0.25f;
        if (target.rgb) target.rgb[edges[e]] = color;
        if (target.luminance) target.luminance[edges[e]] = luminance_of(color);
        if (out.silhouette) out.silhouette->ptr<uint8_t>(static_cast<int>(v))[edges[e]] = 1;
      }
    }
  });
}

bool ProjectObjectBox(const Object& ob, double t, const RigidTransform& world_from_camera, const CameraModel& cam,
                      cv::Rect2d* box) {
  const RigidTransform camera_from_body = world_from_camera.inverse() * ob.motion(t).world_from_body;
  std::vector<Eigen::Vector3d> pts;
  const auto edge_points = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    // Points along the 12 edges of [lo, hi] (dense, so distortion bends are covered).
    constexpr int kSteps = 16;
    for (int axis = 0; axis < 3; ++axis) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int ca = 0; ca < 2; ++ca) {
        for (int cb = 0; cb < 2; ++cb) {
          for (int s = 0; s <= kSteps; ++s) {
            Eigen::Vector3d p;
            p[axis] = lo[axis] + (hi[axis] - lo[axis]) * s / kSteps;
            p[a] = ca ? hi[a] : lo[a];
            p[b] = cb ? hi[b] : lo[b];
            pts.push_back(p);
          }
        }
      }
    }
  };
  switch (ob.shape) {
    case ShapeKind::kBox: edge_points(-ob.size, ob.size); break;
    case ShapeKind::kRect: edge_points(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(ob.size.x(), ob.size.y(), 0)); break;
    case ShapeKind::kSphere: {
      // The silhouette: points of the sphere whose normal is perpendicular to the view ray.
      const Eigen::Vector3d c = camera_from_body.translation;
      const double r = ob.size.x(), dist = c.norm();
      if (dist <= r) return false;
      const Eigen::Vector3d axis = c / dist;
      Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
      const double along = r * r / dist, rad = r * std::sqrt(1 - (r / dist) * (r / dist));
      for (int k = 0; k < 128; ++k) {
        const double a = 2 * M_PI * k / 128;
        pts.push_back(c - axis * along + (e1 * std::cos(a) + e2 * std::sin(a)) * rad * 1.0005);
      }
      break;
    }
    case ShapeKind::kPlane: return false;
  }
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  int seen = 0;
  for (const auto& p_body : pts) {
    const Eigen::Vector3d p = ob.shape == ShapeKind::kSphere ? p_body : camera_from_body.apply(p_body);
    if (p.z() <= 1e-3) continue;
    const auto px = cam.project(p);
    if (!px) continue;
    ++seen;
    // Pixel centres are at integers; a pixel covers +-0.5 around it.
    x0 = std::min(x0, px->x()), y0 = std::min(y0, px->y());
    x1 = std::max(x1, px->x()), y1 = std::max(y1, px->y());
  }
  if (seen == 0) return false;
  x0 = std::max(x0, -0.5), y0 = std::max(y0, -0.5);
  x1 = std::min(x1, cam.width() - 0.5), y1 = std::min(y1, cam.height() - 0.5);
  if (x1 <= x0 || y1 <= y0) return false;
  *box = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
  return true;
}

double ObjectVisibility(const Scene& scene, size_t object, double t, const RigidTransform& world_from_camera,
                        const CameraModel& cam, const cv::Rect2d& box, int grid) {
  if (object >= scene.objects.size() || box.width <= 0 || box.height <= 0 || grid <= 0) return 0.0;
  const PosedScene ps = PoseScene(scene, t, world_from_camera);
  const int id = static_cast<int>(object);
  int on_object = 0, seen = 0;
  for (int j = 0; j < grid; ++j) {
    for (int i = 0; i < grid; ++i) {
      const Eigen::Vector2d px(box.x + (i + 0.5) * box.width / grid, box.y + (j + 0.5) * box.height / grid);
      const Eigen::Vector3d ray_c = cam.unproject(px);
      const Eigen::Vector3d d_world = Rotate(ps.R, ray_c);
      if (Cast(scene, ps, ray_c, d_world, id).object != id) continue;  // outside the object's silhouette
      ++on_object;
      if (Cast(scene, ps, ray_c, d_world).object == id) ++seen;
    }
  }
  return on_object == 0 ? 0.0 : static_cast<double>(seen) / on_object;
}

namespace {

void AppendPose(const RigidTransform& x, std::vector<double>* key) {
  key->insert(key->end(), x.rotation.data(), x.rotation.data() + 9);
  key->insert(key->end(), x.translation.data(), x.translation.data() + 3);
}

}  // namespace

std::vector<double> RenderKey(const Scene& scene, double t, const RigidTransform& world_from_camera) {
  std::vector<double> key;
  key.reserve(12 * (scene.objects.size() + 1) + 8);
  AppendPose(world_from_camera, &key);
  for (const Object& ob : scene.objects) {
    AppendPose(ob.motion(t).world_from_body, &key);
    for (const TexturePtr& tex : ob.textures) tex->append_state(t, &key);
  }
  return key;
}

const cv::Mat* RenderMemo::lookup(const std::vector<double>& key) {
  for (Entry& e : entries_) {
    // Compared as bits: -0 and 0, or two NaNs, are different keys (never a wrong hit).
    if (e.key.size() != key.size() || std::memcmp(e.key.data(), key.data(), key.size() * sizeof(double)) != 0) continue;
    e.used = ++clock_;
    ++hits_;
    return &e.image;
  }
  return nullptr;
}

bool RenderMemo::find(const std::vector<double>& key, cv::Mat* out) {
  const cv::Mat* image = lookup(key);
  if (image) image->copyTo(*out);
  return image != nullptr;
}

RenderMemo::Entry* RenderMemo::slot() {
  if (entries_.size() < capacity_) return &entries_.emplace_back();
  return &*std::min_element(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.used < b.used; });
}

void RenderMemo::store(std::vector<double> key, const cv::Mat& image) {
  if (capacity_ == 0) return;
  Entry* e = slot();
  e->key = std::move(key);
  image.copyTo(e->image);
  e->used = ++clock_;
}

void RenderMemo::store_swap(std::vector<double> key, cv::Mat* image) {
  if (capacity_ == 0) return;
  Entry* e = slot();
  e->key = std::move(key);
  std::swap(e->image, *image);
  e->used = ++clock_;
}

}  // namespace saccade::sim
