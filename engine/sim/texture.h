// Procedural surface textures with real edges and contrast. Each is evaluated
// at surface coordinates (u, v) in metres with the footprint of one pixel there
// (metres), and box-filters itself over that footprint, so edges are
// anti-aliased and fine detail fades out with distance instead of flickering
// (which would make spurious events).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace saccade::sim {

using Rgb = cv::Vec3f;  // linear reflectance in [0, 1]

class Texture {
 public:
  virtual ~Texture() = default;
  // Reflectance at (u, v) metres, time t seconds (for screens that blink).
  virtual Rgb at(double u, double v, double footprint_m, double t_s) const = 0;
  // at() at n points (u[k], v[k], footprint fp[k]), to the bit; textures that
  // gain from it (value noise) compute many points at once.
  virtual void at_many(const double* u, const double* v, const double* fp, size_t n, double t_s, Rgb* out) const;
  // Appends what makes the texture look as it does at t: two times with equal
  // values look the same everywhere (a screen's whiteness, say). A texture that
  // does not change with time appends nothing. Renders are reused on this.
  virtual void append_state(double t_s, std::vector<double>* state) const {
    (void)t_s;
    (void)state;
  }
};

using TexturePtr = std::shared_ptr<const Texture>;

TexturePtr Uniform(Rgb color);
// Checker of square cells of `cell_m`, colours a and b; (0, 0) is a corner of an `a` cell.
TexturePtr Checker(double cell_m, Rgb a, Rgb b);
// Stripes across u with period `period_m` (duty 50 %).
TexturePtr Stripes(double period_m, Rgb a, Rgb b);
// Band-limited value noise (octaves from `scale_m` down), mean `base`, amplitude `contrast`.
TexturePtr Noise(double scale_m, Rgb base, double contrast, unsigned seed);
// Asphalt with lane markings every `lane_m` along u (markings 0.15 m wide, dashed along v).
TexturePtr Road(double lane_m, unsigned seed);
// The rear of a car, u across [0, w], v up [0, h]: body, rear window, lights, plate, bumper.
TexturePtr CarRear(double w_m, double h_m, Rgb body);
// A person / cyclist silhouette's clothing: vertical bands of colour with noise.
TexturePtr Clothing(Rgb top, Rgb bottom, double height_m, unsigned seed);
// A screen showing a checkerboard of `cols` x `rows` squares of `square_m`, offset
// by (margin_m, margin_m), that shows white during the second half of every
// `period_s` ("blinks"), switching over `ramp_s` like an LCD; `period_s` <= 0 shows it always.
TexturePtr BlinkingCheckerboard(int cols, int rows, double square_m, double margin_m, double period_s,
                                double ramp_s = 0.001);
// A texture that is `inner` inside [u0, u1] x [v0, v1] and `outer` elsewhere.
TexturePtr Patch(TexturePtr outer, TexturePtr inner, double u0, double v0, double u1, double v1);
// `a` where the luminance of `mask` is below threshold - softness / 2, `b` above
// threshold + softness / 2, mixed by a smooth step between.
TexturePtr Blend(TexturePtr mask, TexturePtr a, TexturePtr b, double threshold, double softness);

}  // namespace saccade::sim
