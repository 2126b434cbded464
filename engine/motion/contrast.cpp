#include "engine/motion/contrast.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace saccade::motion {

const char* ObjectiveName(Objective o) {
  switch (o) {
    case Objective::kVariance: return "variance";
    case Objective::kMeanSquare: return "mean-square";
    case Objective::kGradientMagnitude: return "gradient-magnitude";
  }
  return "?";
}

std::optional<Objective> ParseObjective(const std::string& name) {
  for (Objective o : {Objective::kVariance, Objective::kMeanSquare, Objective::kGradientMagnitude})
    if (name == ObjectiveName(o)) return o;
  return std::nullopt;
}

namespace {

constexpr size_t kBlock = 256;  // events per block of the warp / gather / sum loops

// Sobel / 8 as separable correlation kernels, and their adjoints (flipped).
const cv::Mat& DiffKernel() { static const cv::Mat k = (cv::Mat_<double>(3, 1) << -0.5, 0.0, 0.5); return k; }
const cv::Mat& DiffKernelFlipped() { static const cv::Mat k = (cv::Mat_<double>(3, 1) << 0.5, 0.0, -0.5); return k; }
const cv::Mat& SmoothKernel() { static const cv::Mat k = (cv::Mat_<double>(3, 1) << 0.25, 0.5, 0.25); return k; }

// In the image's own precision (the kernels are converted to it).
void Filter(const cv::Mat& src, cv::Mat* dst, const cv::Mat& kx, const cv::Mat& ky) {
  cv::sepFilter2D(src, *dst, src.depth(), kx, ky, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT | cv::BORDER_ISOLATED);
}

// Sum and sum of squares of an image in one pass (four accumulators each, in double).
template <typename T>
void SumsOf(const cv::Mat& img, double* sum, double* sum_sq) {
  double s[4] = {0, 0, 0, 0}, q[4] = {0, 0, 0, 0};
  for (int r = 0; r < img.rows; ++r) {
    const T* p = img.ptr<T>(r);
    int c = 0;
    for (; c + 4 <= img.cols; c += 4)
      for (int k = 0; k < 4; ++k) {
        const double x = p[c + k];
        s[k] += x;
        q[k] += x * x;
      }
    for (; c < img.cols; ++c) {
      const double x = p[c];
      s[0] += x;
      q[0] += x * x;
    }
  }
  *sum = (s[0] + s[1]) + (s[2] + s[3]);
  *sum_sq = (q[0] + q[1]) + (q[2] + q[3]);
}

void Sums(const cv::Mat& img, double* sum, double* sum_sq) {
  if (img.depth() == CV_32F) SumsOf<float>(img, sum, sum_sq);
  else SumsOf<double>(img, sum, sum_sq);
}

}  // namespace

std::vector<std::unique_ptr<ContrastFunction::Buffers>>& ContrastFunction::Pool() {
  thread_local std::vector<std::unique_ptr<Buffers>> pool;  // the buffers of destroyed functions
  return pool;
}

std::unique_ptr<ContrastFunction::Buffers> ContrastFunction::TakeBuffers() {
  auto& pool = Pool();
  if (pool.empty()) return std::make_unique<Buffers>();
  auto b = std::move(pool.back());
  pool.pop_back();
  return b;
}

ContrastFunction::~ContrastFunction() {
  auto& pool = Pool();
  if (pool.size() < 4) pool.push_back(std::move(buf_));
}

ContrastFunction::ContrastFunction(const WindowEvents& events, const WarpModel& model, const PixelRoi& roi,
                                   const ContrastOptions& options)
    : ev_(events), model_(model), roi_(roi), opt_(options) {
  if (roi_.empty()) roi_ = {0, 0, 1, 1};
  if (opt_.sigma_px > 0) {
    const int half = std::max(1, static_cast<int>(std::ceil(3 * opt_.sigma_px)));
    kernel_ = cv::getGaussianKernel(2 * half + 1, opt_.sigma_px, opt_.single_precision ? CV_32F : CV_64F);
  }
  // Votes go to an image with a one-pixel zero border, so that the four bilinear
  // neighbours of any event inside (-1, w) x (-1, h) exist without checks; the
  // border is not part of the ROI (its votes are dropped, its adjoint is zero).
  // Vote() clears the image each time; the adjoint's border is cleared before the
  // first gradient (a whole-sensor image costs as much to clear as to vote into).
  padded_.create(roi_.height() + 2, roi_.width() + 2, opt_.single_precision ? CV_32F : CV_64F);
  votes_ = padded_(cv::Rect(1, 1, roi_.width(), roi_.height()));
  // Events in the order of their unwarped image row (a counting sort), so that the
  // votes of consecutive events land in nearby memory.
  const size_t n = ev_.size();
  const int rows = roi_.height() + 2;
  std::vector<uint32_t> start(static_cast<size_t>(rows) + 1, 0), row_of(n);
  for (size_t i = 0; i < n; ++i) {
    const double v = ev_.frame.fy * ev_.y[i] + ev_.frame.cy - roi_.y0 + 1;
    row_of[i] = static_cast<uint32_t>(std::clamp(static_cast<int>(v), 0, rows - 1));
    ++start[row_of[i] + 1];
  }
  for (int r = 0; r < rows; ++r) start[static_cast<size_t>(r) + 1] += start[static_cast<size_t>(r)];
  u_.resize(n);
  v_.resize(n);
  dt_.resize(n);
  const double ox = ev_.frame.cx - roi_.x0 + 1, oy = ev_.frame.cy - roi_.y0 + 1;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t k = start[row_of[i]]++;
    u_[k] = static_cast<float>(ev_.frame.fx * ev_.x[i] + ox);
    v_[k] = static_cast<float>(ev_.frame.fy * ev_.y[i] + oy);
    dt_[k] = ev_.dt[i];
  }
  if (opt_.normalized) {
    const double zero[kMaxWarpParams] = {0, 0, 0, 0, 0, 0};
    opt_.normalized = false;
    identity_ = Evaluate(zero);
    opt_.normalized = true;
    if (!(identity_ > 0)) identity_ = 1;
    evaluations_ = 0;
  }
}

void ContrastFunction::Blur(const cv::Mat& src, cv::Mat* dst) const {
  if (kernel_.empty()) {
    src.copyTo(*dst);
    return;
  }
  Filter(src, dst, kernel_, kernel_);
}

bool ContrastFunction::PixelFlow(const double* theta, double A[6]) const {
  if (model_.kind == WarpKind::kRotation) return false;
  // Every other model moves p by (M p + b) dt in normalised coordinates; in padded
  // ROI pixels (u = fx x + ox, v = fy y + oy) that is (A u + c) dt with
  // A = [M00, M01 fx/fy; M10 fy/fx, M11] and c = (fx b_x, fy b_y) - A (ox, oy).
  double M[4] = {0, 0, 0, 0}, b[2] = {0, 0};
  const double* t = theta;
  switch (model_.kind) {
    case WarpKind::kTranslation: b[0] = t[0]; b[1] = t[1]; break;
    case WarpKind::kAffine: M[0] = t[0]; M[1] = t[1]; M[2] = t[2]; M[3] = t[3]; b[0] = t[4]; b[1] = t[5]; break;
    case WarpKind::kSimilarity: M[0] = t[3]; M[1] = -t[2]; M[2] = t[2]; M[3] = t[3]; b[0] = t[0]; b[1] = t[1]; break;
    case WarpKind::kTimeVariantAffine: M[0] = M[3] = t[2]; b[0] = -t[0]; b[1] = -t[1]; break;
    case WarpKind::kScaling: M[0] = M[3] = t[0]; b[0] = -t[0] * model_.cx; b[1] = -t[0] * model_.cy; break;
    case WarpKind::kRotation: return false;
  }
  const double fx = ev_.frame.fx, fy = ev_.frame.fy;
  const double ox = ev_.frame.cx - roi_.x0 + 1, oy = ev_.frame.cy - roi_.y0 + 1;
  A[0] = M[0];
  A[1] = M[1] * fx / fy;
  A[2] = M[2] * fy / fx;
  A[3] = M[3];
  A[4] = fx * b[0] - A[0] * ox - A[1] * oy;
  A[5] = fy * b[1] - A[2] * ox - A[3] * oy;
  return true;
}

void ContrastFunction::WarpBlock(const double A[6], size_t begin, size_t count, double* qx, double* qy) const {
  // Straight-line arithmetic over contiguous arrays: the compiler turns it into SIMD.
  const float *U = u_.data() + begin, *V = v_.data() + begin, *D = dt_.data() + begin;
  for (size_t k = 0; k < count; ++k) {
    const double u = U[k], v = V[k], dt = D[k];
    qx[k] = u + (A[0] * u + A[1] * v + A[4]) * dt;
    qy[k] = v + (A[2] * u + A[3] * v + A[5]) * dt;
  }
}

void ContrastFunction::Vote(const double* theta) {
  if (opt_.single_precision) VoteInto<float>(theta);
  else VoteInto<double>(theta);
}

template <typename T>
void ContrastFunction::VoteInto(const double* theta) {
  std::fill_n(padded_.ptr<T>(), padded_.total(), T(0));  // continuous; quicker than setTo
  const int w = roi_.width(), h = roi_.height(), stride = w + 2;
  T* V = padded_.ptr<T>();
  const size_t n = u_.size();
  const auto vote = [&](double qx, double qy) {
    if (!(qx > 0 && qy > 0 && qx < w + 1 && qy < h + 1)) return;
    const int ix = static_cast<int>(qx), iy = static_cast<int>(qy);
    const double ax = qx - ix, ay = qy - iy;
    T* p = V + static_cast<ptrdiff_t>(iy) * stride + ix;
    p[0] += static_cast<T>((1 - ax) * (1 - ay));
    p[1] += static_cast<T>(ax * (1 - ay));
    p[stride] += static_cast<T>((1 - ax) * ay);
    p[stride + 1] += static_cast<T>(ax * ay);
  };
  double A[6];
  if (PixelFlow(theta, A)) {
    // Blocks: the warp of a block in SIMD; only the scatter of the votes stays scalar.
    alignas(64) double qx[kBlock], qy[kBlock];
    for (size_t b = 0; b < n; b += kBlock) {
      const size_t m = std::min(kBlock, n - b);
      WarpBlock(A, b, m, qx, qy);
      for (size_t k = 0; k < m; ++k) vote(qx[k], qy[k]);
    }
    return;
  }
  const double fx = ev_.frame.fx, fy = ev_.frame.fy;
  const double ox = ev_.frame.cx - roi_.x0 + 1, oy = ev_.frame.cy - roi_.y0 + 1;
  for (size_t i = 0; i < n; ++i) {
    double wx, wy;
    model_.apply(theta, (u_[i] - ox) / fx, (v_[i] - oy) / fy, dt_[i], &wx, &wy);
    vote(fx * wx + ox, fy * wy + oy);
  }
}

void ContrastFunction::Gradient(const double* theta, double* grad) const {
  const int P = model_.num_params();
  const int w = roi_.width(), h = roi_.height(), stride = w + 2;
  const size_t n = u_.size();
  // The bilinear slopes of the adjoint at an event come from its four pixels. A window
  // with more events than pixels (a dense box) reads them from a table made once per
  // pixel; a sparse one (a whole-sensor batch: 75 k events, 925 k pixels) computes them
  // per event, the same arithmetic without a 30 MB table to write and read back.
  const bool table = n > static_cast<size_t>(stride) * static_cast<size_t>(h + 2);
  if (table) {
    // Its last row and column see zeros past the border.
    slopes_.resize(static_cast<size_t>(stride) * static_cast<size_t>(h + 2));
    for (int r = 0; r < h + 2; ++r) {
      const double* a = adj_padded_.ptr<double>(r);
      const double* b = r + 1 < h + 2 ? adj_padded_.ptr<double>(r + 1) : nullptr;
      Slope* out = slopes_.data() + static_cast<size_t>(r) * static_cast<size_t>(stride);
      for (int c = 0; c < stride; ++c) {
        const double h00 = a[c], h10 = c + 1 < stride ? a[c + 1] : 0.0;
        const double h01 = b ? b[c] : 0.0, h11 = b && c + 1 < stride ? b[c + 1] : 0.0;
        out[c] = {h10 - h00, h01 - h00, (h11 - h01) - (h10 - h00), 0.0};
      }
    }
  }
  const Slope* S = slopes_.data();
  const double* H = adj_padded_.ptr<double>();
  // d(sum H * votes)/d(position) of one event: the bilinear interpolant's derivatives.
  // Inside the padded image (qx < w + 1, qy < h + 1) all four pixels exist.
  const auto slope = [&](double qx, double qy, double* dx, double* dy) {
    if (!(qx > 0 && qy > 0 && qx < w + 1 && qy < h + 1)) return false;
    const int ix = static_cast<int>(qx), iy = static_cast<int>(qy);
    const double ax = qx - ix, ay = qy - iy;
    const ptrdiff_t at = static_cast<ptrdiff_t>(iy) * stride + ix;
    if (table) {
      const Slope& p = S[at];
      *dx = p.top + ay * p.cross;
      *dy = p.left + ax * p.cross;
      return true;
    }
    const double h00 = H[at], h10 = H[at + 1], h01 = H[at + stride], h11 = H[at + stride + 1];
    const double top = h10 - h00, left = h01 - h00, cross = (h11 - h01) - (h10 - h00);
    *dx = top + ay * cross;
    *dy = left + ax * cross;
    return true;
  };
  double A[6];
  if (PixelFlow(theta, A)) {
    // Gradient with respect to (A, c), then through the linear map theta -> (A, c).
    // Blocks: warp (SIMD), bilinear slopes (scalar gathers), then the sums in six
    // scalar accumulators (kept in registers).
    double g0 = 0, g1 = 0, g2 = 0, g3 = 0, g4 = 0, g5 = 0;
    alignas(64) double qx[kBlock], qy[kBlock], sx[kBlock], sy[kBlock];
    for (size_t b = 0; b < n; b += kBlock) {
      const size_t m = std::min(kBlock, n - b);
      const float *U = u_.data() + b, *Vv = v_.data() + b, *D = dt_.data() + b;
      WarpBlock(A, b, m, qx, qy);
      for (size_t k = 0; k < m; ++k) {
        double dx, dy;
        if (!slope(qx[k], qy[k], &dx, &dy)) dx = dy = 0;
        sx[k] = dx * D[k];
        sy[k] = dy * D[k];
      }
      for (size_t k = 0; k < m; ++k) {
        const double u = U[k], v = Vv[k];
        g0 += sx[k] * u; g1 += sx[k] * v; g4 += sx[k];
        g2 += sy[k] * u; g3 += sy[k] * v; g5 += sy[k];
      }
    }
    const double G[6] = {g0, g1, g2, g3, g4, g5};
    double zero[kMaxWarpParams] = {0, 0, 0, 0, 0, 0}, A0[6];
    PixelFlow(zero, A0);
    for (int j = 0; j < P; ++j) {
      double unit[kMaxWarpParams] = {0, 0, 0, 0, 0, 0}, Aj[6];
      unit[j] = 1;
      PixelFlow(unit, Aj);
      double g = 0;
      for (int k = 0; k < 6; ++k) g += G[k] * (Aj[k] - A0[k]);
      grad[j] = g;
    }
    return;
  }
  const double fx = ev_.frame.fx, fy = ev_.frame.fy;
  const double ox = ev_.frame.cx - roi_.x0 + 1, oy = ev_.frame.cy - roi_.y0 + 1;
  double g[kMaxWarpParams] = {0, 0, 0, 0, 0, 0};
  double jx[kMaxWarpParams] = {}, jy[kMaxWarpParams] = {};
  for (size_t i = 0; i < n; ++i) {
    double wx, wy, dx, dy;
    model_.apply(theta, (u_[i] - ox) / fx, (v_[i] - oy) / fy, dt_[i], &wx, &wy, jx, jy);
    if (!slope(fx * wx + ox, fy * wy + oy, &dx, &dy)) continue;
    for (int j = 0; j < P; ++j) g[j] += dx * fx * jx[j] + dy * fy * jy[j];
  }
  for (int j = 0; j < P; ++j) grad[j] = g[j];
}

double ContrastFunction::Phi(cv::Mat* dphi, double* dphi_scale) {
  const double npx = static_cast<double>(blurred_.total());
  *dphi_scale = 2.0 / npx;
  switch (opt_.objective) {
    case Objective::kVariance: {
      // From the sums in one pass; the centred copy only for the gradient.
      double sum, sum_sq;
      Sums(blurred_, &sum, &sum_sq);
      const double mean = sum / npx;
      if (dphi) {
        cv::subtract(blurred_, cv::Scalar(mean), work_);
        *dphi = work_;
      }
      return std::max(0.0, sum_sq / npx - mean * mean);
    }
    case Objective::kMeanSquare: {
      if (dphi) *dphi = blurred_;
      return blurred_.dot(blurred_) / npx;
    }
    case Objective::kGradientMagnitude: {
      Filter(blurred_, &gx_, DiffKernel(), SmoothKernel());
      Filter(blurred_, &gy_, SmoothKernel(), DiffKernel());
      const double f = (gx_.dot(gx_) + gy_.dot(gy_)) / npx;
      if (dphi) {
        Filter(gx_, &work_, DiffKernelFlipped(), SmoothKernel());
        Filter(gy_, &work2_, SmoothKernel(), DiffKernelFlipped());
        work_ += work2_;
        *dphi = work_;
      }
      return f;
    }
  }
  return 0;
}

double ContrastFunction::Evaluate(const double* theta, double* grad) {
  ++evaluations_;
  Vote(theta);
  Blur(votes_, &blurred_);
  cv::Mat dphi;
  double dphi_scale = 1;
  double f = Phi(grad ? &dphi : nullptr, &dphi_scale);
  const double scale = opt_.normalized ? 1.0 / identity_ : 1.0;
  f *= scale;
  if (!grad) return f;
  CV_Assert(!opt_.single_precision);  // a solver needs the double objective (contrast.h)
  if (!adjoint_ready_) {
    adj_padded_.create(roi_.height() + 2, roi_.width() + 2, CV_64F);
    adj_padded_.setTo(0);
    adjoint_ready_ = true;
  }
  cv::Mat adj = adj_padded_(cv::Rect(1, 1, roi_.width(), roi_.height()));
  Blur(dphi, &adj);  // into the padded image's interior (its size and type: no reallocation)
  CV_DbgAssert(adj.data == adj_padded_.ptr<uchar>(1) + sizeof(double));
  Gradient(theta, grad);
  const int P = model_.num_params();
  for (int j = 0; j < P; ++j) grad[j] *= scale * dphi_scale;
  return f;
}

cv::Mat ContrastFunction::Iwe(const double* theta) {
  Vote(theta);
  cv::Mat out;
  Blur(votes_, &out);
  if (out.depth() != CV_64F) out.convertTo(out, CV_64F);
  else if (kernel_.empty()) out = out.clone();
  return out;
}

}  // namespace saccade::motion
