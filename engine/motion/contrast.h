// Contrast of the image of warped events (IWE) and its analytic gradient.
//
// IWE: every warped event votes bilinearly into the four pixels around it, inside
// a region of interest of the undistorted pixel frame; the vote image is blurred
// with a Gaussian (sigma 1 px by default, zero outside the ROI). Objectives
// (Gallego et al., CVPR 2018 and CVPR 2019):
//   variance            mean((I - mean I)^2)
//   mean-square         mean(I^2)
//   gradient-magnitude  mean(|Sobel(I) / 8|^2)
// and their normalised forms, divided by the value for the identity warp.
//
// Gradient: every objective is f = phi(B V), with V the vote image, B the blur.
// With R = dphi/dI (an image), df/dtheta = sum_k grad(B^T R)(W_k) . dW_k/dtheta,
// so one extra blur and one pass over the events give all derivatives at once
// (B is symmetric with zero borders, so B^T = B). The pixel derivatives are those
// of the bilinear interpolant of B^T R, which is exactly what bilinear voting differentiates to.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <memory>
#include <vector>

#include "engine/motion/warp.h"
#include "engine/motion/window_events.h"

namespace saccade::motion {

enum class Objective { kVariance, kMeanSquare, kGradientMagnitude };
const char* ObjectiveName(Objective o);  // variance, mean-square, gradient-magnitude
std::optional<Objective> ParseObjective(const std::string& name);

struct ContrastOptions {
  Objective objective = Objective::kVariance;
  bool normalized = false;  // divide by the identity warp's value
  double sigma_px = 1.0;    // Gaussian blur of the IWE; 0: none
  // Single-precision images: about twice as fast on a whole-sensor IWE (half the bytes,
  // twice the SIMD width of the blur), for values that are compared or reported. Not
  // for a solver, so no gradient: float votes make the objective a staircase at about
  // 1e-7 of its value, which a line search on a flat objective (a sparse window far
  // from any sharp warp) climbs as if it were real.
  bool single_precision = false;
};

class ContrastFunction {
 public:
  // `events` must outlive the function. The ROI is in undistorted pixels.
  ContrastFunction(const WindowEvents& events, const WarpModel& model, const PixelRoi& roi,
                   const ContrastOptions& options = {});
  ~ContrastFunction();
  ContrastFunction(const ContrastFunction&) = delete;
  ContrastFunction& operator=(const ContrastFunction&) = delete;

  int num_params() const { return model_.num_params(); }
  const WarpModel& model() const { return model_; }
  const WindowEvents& events() const { return ev_; }
  const PixelRoi& roi() const { return roi_; }
  // The objective at theta; its gradient in `grad` (num_params values) when given
  // (not with single_precision).
  double Evaluate(const double* theta, double* grad = nullptr);
  // The blurred IWE (CV_64F, ROI size) at theta.
  cv::Mat Iwe(const double* theta);
  // Identity-warp value used by the normalised objectives.
  double identity_value() const { return identity_; }
  size_t evaluations() const { return evaluations_; }

 private:
  void Vote(const double* theta);
  template <typename T>
  void VoteInto(const double* theta);
  void Gradient(const double* theta, double* grad) const;  // of sum(adjoint * votes)
  bool PixelFlow(const double* theta, double A[6]) const;   // false for rotation
  // Padded-ROI positions of events [begin, begin + count) moved by the pixel flow A.
  void WarpBlock(const double A[6], size_t begin, size_t count, double* qx, double* qy) const;
  // Objective of blurred_; dphi/dI = *dphi * *dphi_scale when dphi is given.
  double Phi(cv::Mat* dphi, double* dphi_scale);
  void Blur(const cv::Mat& src, cv::Mat* dst) const;

  // Per padded pixel, the bilinear slopes of the adjoint: (right - here, below - here,
  // the cross term, unused), so an event's slopes are one aligned load.
  struct alignas(32) Slope {
    double top, left, cross, pad;
  };
  // The images and arrays: taken from a per-thread pool and given back by the
  // destructor, so that a function made per window (one per estimate, as the TTC
  // runner does) reuses the last one's memory instead of faulting in fresh pages.
  struct Buffers {
    std::vector<float> u, v, dt;
    cv::Mat padded, blurred, work, work2, gx, gy, adj_padded;
    std::vector<Slope> slopes;
  };
  static std::unique_ptr<Buffers> TakeBuffers();
  static std::vector<std::unique_ptr<Buffers>>& Pool();  // this thread's

  const WindowEvents& ev_;
  WarpModel model_;
  PixelRoi roi_;
  ContrastOptions opt_;
  cv::Mat kernel_;                 // 1-D Gaussian
  std::unique_ptr<Buffers> buf_ = TakeBuffers();
  std::vector<float>&u_ = buf_->u, &v_ = buf_->v, &dt_ = buf_->dt;  // the events in padded ROI pixels, by image row (float: half the bytes to stream)
  cv::Mat& padded_ = buf_->padded;
  cv::Mat votes_;                  // the ROI inside padded_
  cv::Mat &blurred_ = buf_->blurred, &work_ = buf_->work, &work2_ = buf_->work2, &gx_ = buf_->gx, &gy_ = buf_->gy,
          &adj_padded_ = buf_->adj_padded;
  std::vector<Slope>& slopes_ = buf_->slopes;
  double identity_ = 1;
  size_t evaluations_ = 0;
  bool adjoint_ready_ = false;  // adj_padded_ allocated, its border zero
};

}  // namespace saccade::motion
