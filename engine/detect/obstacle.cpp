#include "engine/detect/obstacle.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace saccade::detect {

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// The four pixels nearest a sub-pixel position (those inside the image).
template <typename F>
void FourNeighbours(float x, float y, int w, int h, F&& f) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  for (int dy = 0; dy <= 1; ++dy)
    for (int dx = 0; dx <= 1; ++dx) {
      const int xx = x0 + dx, yy = y0 + dy;
      if (xx >= 0 && yy >= 0 && xx < w && yy < h) f(static_cast<size_t>(yy) * static_cast<size_t>(w) + static_cast<size_t>(xx));
    }
}

}  // namespace

const char* ObstacleMethodName(ObstacleMethod m) {
  switch (m) {
    case ObstacleMethod::kMreq: return "mreq";
    case ObstacleMethod::kFast: return "fast";
    case ObstacleMethod::kFalanga: return "falanga";
  }
  return "?";
}

Result<ObstacleMethod> ParseObstacleMethod(const std::string& name) {
  if (name == "mreq") return ObstacleMethod::kMreq;
  if (name == "fast") return ObstacleMethod::kFast;
  if (name == "falanga") return ObstacleMethod::kFalanga;
  return Status::InvalidArgument("unknown obstacle method '" + name + "' (mreq, fast, falanga)");
}

int64_t NextWindowUs(const AdaptiveWindow& p, bool detected_before, double c, int64_t previous_us) {
  if (detected_before) {
    const double dt = p.n / std::max(c, p.n) * static_cast<double>(previous_us);
    return std::max(static_cast<int64_t>(std::llround(dt)), p.dt_min_us);
  }
  if (std::min(c, p.n) <= 0) return p.dt_max_us;
  const double dt = p.n / std::min(c, p.n) * static_cast<double>(p.dt_min_us);
  return std::min(static_cast<int64_t>(std::llround(dt)), p.dt_max_us);
}

cv::Mat MreqDisplayImage(const EventSpan& window, int width, int height, int k) {
  cv::Mat heat(height, width, CV_8UC3, cv::Scalar(0, 0, 0));
  if (window.empty() || width <= 0 || height <= 0) return heat;
  std::vector<WarpedEvent> ev;
  ev.reserve(window.size());
  for (const Event& e : window)
    if (e.x < width && e.y < height) ev.push_back({static_cast<float>(e.x), static_cast<float>(e.y), e.t_us});
  cv::Mat m, gray;
  std::vector<uint8_t> counts;
  cv::Rect active;
  MreqImage(ev, width, height, k, window.front().t_us, &m, &counts, &active);
  double lo = 0, hi = 0;
  cv::minMaxLoc(m, &lo, &hi);
  m.convertTo(gray, CV_8U, hi > 0 ? 255.0 / hi : 0.0);
  cv::applyColorMap(gray, heat, cv::COLORMAP_INFERNO);
  heat.setTo(cv::Scalar(0, 0, 0), gray == 0);
  return heat;
}

void MreqImage(const std::vector<WarpedEvent>& events, int w, int h, int k, int64_t t0, cv::Mat* out,
               std::vector<uint8_t>* counts, cv::Rect* active) {
  const size_t pixels = static_cast<size_t>(w) * static_cast<size_t>(h);
  const int K = std::clamp(k, 1, 255);
  // The queue holds each pixel's K newest timestamps, and the image is their
  // mean with empty slots 0. Events arrive in time order, so the K newest of a
  // pixel are the first K met going backwards: one pass from the end that adds
  // a timestamp while the pixel has fewer than K gives the same sums as the
  // FIFO of the paper, without storing the queue. (Timestamps t - t0 + 1 in us
  // are whole numbers; float sums of up to 255 of them stay exact for windows
  // up to 65 ms.)
  counts->assign(pixels, 0);
  uint8_t* c = counts->data();
  out->create(h, w, CV_32F);
  out->setTo(0);
  float* o = out->ptr<float>();
  float fx0 = static_cast<float>(w), fy0 = static_cast<float>(h), fx1 = -1, fy1 = -1;
  const auto add = [&](size_t p, float t) {
    if (c[p] < K) o[p] += t, ++c[p];
  };
  for (size_t i = events.size(); i-- > 0;) {
    const WarpedEvent& e = events[i];
    const float t = static_cast<float>(e.t_us - t0 + 1);
    fx0 = std::min(fx0, e.x), fy0 = std::min(fy0, e.y), fx1 = std::max(fx1, e.x), fy1 = std::max(fy1, e.y);
    const int x0 = static_cast<int>(e.x), y0 = static_cast<int>(e.y);  // e.x, e.y >= 0: truncation is floor
    if (x0 + 1 < w && y0 + 1 < h) {
      const size_t p = static_cast<size_t>(y0) * static_cast<size_t>(w) + static_cast<size_t>(x0);
      add(p, t), add(p + 1, t), add(p + static_cast<size_t>(w), t), add(p + static_cast<size_t>(w) + 1, t);
    } else {
      FourNeighbours(e.x, e.y, w, h, [&](size_t p) { add(p, t); });
    }
  }
  if (events.empty()) {
    if (active) *active = cv::Rect();
    return;
  }
  // The four neighbours of every event lie in floor(min) .. floor(max) + 1.
  const cv::Rect r = cv::Rect(cv::Point(static_cast<int>(std::floor(fx0)), static_cast<int>(std::floor(fy0))),
                              cv::Point(static_cast<int>(std::floor(fx1)) + 2, static_cast<int>(std::floor(fy1)) + 2)) &
                     cv::Rect(0, 0, w, h);
  const float inv_k = 1.0f / static_cast<float>(K);
  for (int y = r.y; y < r.y + r.height; ++y) {
    float* row = out->ptr<float>(y);
    for (int x = r.x; x < r.x + r.width; ++x) row[x] *= inv_k;
  }
  if (active) *active = r;
}

void TimeImage(const std::vector<WarpedEvent>& events, int w, int h, int64_t t0, cv::Mat* out, cv::Mat* count,
               cv::Rect* active) {
  out->create(h, w, CV_32F);
  out->setTo(0);
  count->create(h, w, CV_32F);
  count->setTo(0);
  float* o = out->ptr<float>();
  float* c = count->ptr<float>();
  for (const WarpedEvent& e : events) {
    const float t = static_cast<float>(e.t_us - t0 + 1);
    FourNeighbours(e.x, e.y, w, h, [&](size_t p) {
      o[p] += t;
      c[p] += 1;
    });
  }
  const size_t pixels = static_cast<size_t>(w) * static_cast<size_t>(h);
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  for (size_t p = 0; p < pixels; ++p)
    if (c[p] > 0) {
      o[p] /= c[p];
      const int x = static_cast<int>(p % static_cast<size_t>(w)), y = static_cast<int>(p / static_cast<size_t>(w));
      x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    }
  if (active) *active = x1 < 0 ? cv::Rect() : cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

void NormaliseAndThreshold(const cv::Mat& t, cv::Rect active, cv::Mat* result) {
  CV_Assert(t.type() == CV_32F);
  const cv::Rect full(0, 0, t.cols, t.rows);
  active = active.area() > 0 ? (active & full) : full;
  result->create(t.size(), CV_8U);
  result->setTo(0);
  cv::Mat& out = *result;
  const cv::Mat a = t(active);
  double lo = 0, hi = 0;
  cv::minMaxIdx(a, &lo, &hi);
  if (active != full) lo = std::min(lo, 0.0);  // the rest of the image is zero
  if (!(hi > lo)) return;
  // N = (T - lo) / (hi - lo) and theta = mean(N), so N >= theta exactly when T >= mean(T).
  const float mean = static_cast<float>(cv::sum(a)[0] / static_cast<double>(t.total())), flo = static_cast<float>(lo);
  const float scale = static_cast<float>(255.0 / (hi - lo));
  for (int y = active.y; y < active.y + active.height; ++y) {
    const float* v = t.ptr<float>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    const int x0 = active.x, x1 = active.x + active.width;
    for (int x = x0; x < x1; ++x) {
      // Both sides computed, so that the compiler may vectorise the select.
      const uint8_t n = static_cast<uint8_t>(static_cast<int>((v[x] - flo) * scale + 0.5f));
      o[x] = v[x] >= mean ? n : uint8_t{0};
    }
  }
}

namespace {

// Mean of a k x k window of an 8-bit image, zero beyond it, rounded like
// OpenCV's blur ((sum + k^2 / 2) / k^2): column sums of k rows then sums of k
// columns, in 16-bit lanes the compiler vectorises (OpenCV 4.6's box filter
// takes 0.1 ms on a 346x260 image; this takes a fraction of it).
void BoxMean8(const cv::Mat& in, int k, std::vector<uint16_t>* cols, cv::Mat* out) {
  const int r = k / 2, w = in.cols, h = in.rows;
  const float half = static_cast<float>(k * k / 2), inv_area = 1.0f / static_cast<float>(k * k);
  cols->assign(static_cast<size_t>(2 * (w + 2 * r)), 0);
  uint16_t* c = cols->data() + r;             // column sums, zero beyond the row's ends
  uint16_t* s = cols->data() + (w + 2 * r);   // window sums
  out->create(h, w, CV_8U);
  for (int y = 0; y < h; ++y) {
    std::fill(c, c + w, uint16_t{0});
    for (int d = -r; d <= r; ++d) {
      if (y + d < 0 || y + d >= h) continue;
      const uint8_t* src = in.ptr<uint8_t>(y + d);
      for (int x = 0; x < w; ++x) c[x] = static_cast<uint16_t>(c[x] + src[x]);
    }
    std::fill(s, s + w, uint16_t{0});
    for (int d = -r; d <= r; ++d) {
      const uint16_t* src = c + d;
      for (int x = 0; x < w; ++x) s[x] = static_cast<uint16_t>(s[x] + src[x]);
    }
    // (sum + area / 2) / area exactly: the quotients' fractions are multiples
    // of 1 / area >= 1 / 225, far above the float product's error.
    uint8_t* o = out->ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) o[x] = static_cast<uint8_t>(static_cast<int>((static_cast<float>(s[x]) + half) * inv_area + 1e-3f));
  }
}

}  // namespace

void Denoise(const cv::Mat& thresholded, int mean_filter, int opening, cv::Rect active, FilterWorkspace* ws, cv::Mat* out) {
  CV_Assert(thresholded.type() == CV_8U);
  const cv::Rect full(0, 0, thresholded.cols, thresholded.rows);
  if (active.area() > 0) {
    const int m = mean_filter / 2 + opening + 1;  // how far the filters reach
    active = cv::Rect(active.x - m, active.y - m, active.width + 2 * m, active.height + 2 * m) & full;
  } else {
    active = full;
  }
  // Computed on `active` with zeros beyond it (BORDER_CONSTANT 0, and where
  // `active` stops inside the image the true neighbours are zero too), so the
  // result is the full image's. At the image's own edges, erosion sees the zero
  // border: the opening clears objects touching the edge by less than half the element.
  const cv::Mat src = thresholded(active);
  const cv::Mat* cur = &src;
  if (mean_filter > 1 && mean_filter <= 15) {
    BoxMean8(*cur, mean_filter, &ws->columns, &ws->blurred);
    cur = &ws->blurred;
  } else if (mean_filter > 1) {
    cv::blur(*cur, ws->blurred, cv::Size(mean_filter, mean_filter), cv::Point(-1, -1), cv::BORDER_CONSTANT | cv::BORDER_ISOLATED);
    cur = &ws->blurred;
  }
  if (opening > 1) {
    cv::morphologyEx(*cur, ws->opened, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(opening, opening)),
                     cv::Point(-1, -1), 1, cv::BORDER_CONSTANT | cv::BORDER_ISOLATED, cv::Scalar(0));
    cur = &ws->opened;
  }
  double hi = 0;
  cv::minMaxIdx(*cur, nullptr, &hi);
  out->create(thresholded.size(), CV_8U);
  out->setTo(0);
  cv::Mat dst = (*out)(active);
  cur->convertTo(dst, CV_8U, hi > 0 ? 255.0 / hi : 0.0);
}

namespace {

// Sums of v, v x, v x^2 over columns [x0, x1) of a row.
// Sums of v, v dx, v dx^2 over columns [x0, x1) of a row, dx = x - x0, in
// float (a row holds at most a few hundred terms; the rows are summed in double).
template <typename T>
void RowMoments(const T* row, int x0, int x1, double* s0, double* s1, double* s2) {
  float a = 0, b = 0, c = 0;
  for (int x = x0; x < x1; ++x) {
    const float v = static_cast<float>(row[x]), dx = static_cast<float>(x - x0);
    a += v, b += v * dx, c += v * dx * dx;
  }
  *s0 = a, *s1 = b, *s2 = c;
}

}  // namespace

std::optional<cv::Rect2d> MomentsRoi(const cv::Mat& image, int iterations, double min_area) {
  CV_Assert(image.type() == CV_8U || image.type() == CV_32F);
  double hi = 0;
  int at[2] = {0, 0};
  cv::minMaxIdx(image, nullptr, &hi, nullptr, at);
  if (hi <= 0) return std::nullopt;  // nothing moving
  const cv::Rect2d frame(0, 0, image.cols, image.rows);
  cv::Rect2d roi(at[1] - image.cols / 4.0, at[0] - image.rows / 4.0, image.cols / 2.0, image.rows / 2.0);
  roi &= frame;
  for (int i = 0; i < iterations; ++i) {
    const int x0 = std::max(0, static_cast<int>(std::floor(roi.x))), y0 = std::max(0, static_cast<int>(std::floor(roi.y)));
    const int x1 = std::min(image.cols, static_cast<int>(std::ceil(roi.x + roi.width)));
    const int y1 = std::min(image.rows, static_cast<int>(std::ceil(roi.y + roi.height)));
    // Moments about the ROI's corner (x0, y0), which keeps the sums small.
    double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m02 = 0;
    for (int y = y0; y < y1; ++y) {
      double s0, s1, s2;
      if (image.type() == CV_8U)
        RowMoments(image.ptr<uint8_t>(y), x0, x1, &s0, &s1, &s2);
      else
        RowMoments(image.ptr<float>(y), x0, x1, &s0, &s1, &s2);
      const double dy = y - y0;
      m00 += s0, m10 += s1, m20 += s2, m01 += s0 * dy, m02 += s0 * dy * dy;
    }
    if (m00 <= 0) return std::nullopt;
    const double xr = m10 / m00, yr = m01 / m00;
    const double xb = x0 + xr, yb = y0 + yr;
    // Central second moments; the ROI spans 4 standard deviations in each direction.
    const double ex = 4 * std::sqrt(std::max(0.0, m20 / m00 - xr * xr)), ey = 4 * std::sqrt(std::max(0.0, m02 / m00 - yr * yr));
    if (ex == 0 || ey == 0) return std::nullopt;
    const cv::Rect2d next = cv::Rect2d(xb - ex / 2, yb - ey / 2, ex, ey) & frame;
    const bool same = std::abs(next.x - roi.x) < 0.01 && std::abs(next.y - roi.y) < 0.01 &&
                      std::abs(next.width - roi.width) < 0.01 && std::abs(next.height - roi.height) < 0.01;
    roi = next;
    if (same) break;
  }
  if (roi.area() < min_area) return std::nullopt;
  return roi;
}

double RoiContrast(const cv::Mat& image, const cv::Rect2d& roi) {
  const cv::Rect frame(0, 0, image.cols, image.rows);
  const cv::Rect r = cv::Rect(cv::Point(static_cast<int>(std::floor(roi.x)), static_cast<int>(std::floor(roi.y))),
                              cv::Point(static_cast<int>(std::ceil(roi.x + roi.width)), static_cast<int>(std::ceil(roi.y + roi.height)))) &
                     frame;
  if (r.empty()) return std::numeric_limits<double>::quiet_NaN();
  double inside = 0;
  cv::minMaxIdx(image(r), nullptr, &inside);
  if (!(inside > 0)) return std::numeric_limits<double>::quiet_NaN();
  // The rest of the image as four bands: above, below, left and right of the ROI.
  double outside = 0;
  const cv::Rect bands[4] = {cv::Rect(0, 0, image.cols, r.y), cv::Rect(0, r.y + r.height, image.cols, image.rows - r.y - r.height),
                             cv::Rect(0, r.y, r.x, r.height), cv::Rect(r.x + r.width, r.y, image.cols - r.x - r.width, r.height)};
  for (const cv::Rect& b : bands) {
    if (b.area() <= 0) continue;
    double m = 0;
    cv::minMaxIdx(image(b), nullptr, &m);
    outside = std::max(outside, m);
  }
  return (inside - outside) / inside;
}

Result<std::vector<ObstacleWindow>> RunObstacleDetector(const ObstacleInputs& in, const ObstacleParams& p,
                                                        const Progress& progress) {
  const int w = in.camera.width(), h = in.camera.height();
  if (w <= 0 || h <= 0) return Status::InvalidArgument("the obstacle detector needs the event camera");
  if (p.mean_filter < 1 || p.mean_filter % 2 == 0 || p.opening < 1)
    return Status::InvalidArgument("the mean filter must be odd and the opening at least 1");
  if (p.queue_k < 1 || p.queue_k > 255) return Status::InvalidArgument("the queue length K must be in 1..255");
  if (p.window.dt_min_us <= 0 || p.window.dt_max_us < p.window.dt_min_us || p.window.dt_s_us <= 0 || p.fixed_window_us <= 0)
    return Status::InvalidArgument("time windows must be positive, with dt_min <= dt_max");
  std::vector<ObstacleWindow> out;
  if (in.events.empty()) return out;
  const TimeRange r = in.events.time_range();
  const int64_t start = std::max(r.begin_us, in.from_us), end = std::min(r.end_us, in.to_us);
  const bool adaptive = p.method == ObstacleMethod::kMreq && p.adaptive;
  const bool translate = p.method != ObstacleMethod::kFalanga;

  EgoMotionWarper warper(in.camera);
  std::vector<WarpedEvent> warped;
  std::vector<uint8_t> queue;
  cv::Mat t_image, counts, thr, img;
  FilterWorkspace filters;
  PixelDbscan dbscan(w, h);
  std::vector<PixelXY> pts;
  int64_t t = start, dt = adaptive ? p.window.dt_max_us : p.fixed_window_us;
  bool detected = false;
  while (t < end) {
    if (!progress.report(static_cast<double>(t - start) / static_cast<double>(end - start), "detecting obstacles"))
      return Status::Cancelled();
    if (adaptive) {
      const double c = static_cast<double>(in.events.slice(t, t + p.window.dt_s_us).size());
      dt = NextWindowUs(p.window, detected, c, dt);
    }
    ObstacleWindow win;
    win.t0_us = t, win.t1_us = std::min(t + dt, end);
    t = win.t1_us;
    const EventSpan ev = in.events.slice(win.t0_us, win.t1_us);
    win.events = ev.size();
    if (ev.size() < p.min_events) {
      detected = false;
      out.push_back(std::move(win));
      continue;
    }
    win.ran = true;
    const auto c0 = Clock::now();
    const Eigen::Vector3d omega = in.imu ? MeanAngularRate(*in.imu, win.t0_us, win.t1_us) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d vel =
        translate && in.odometry ? MeanBodyVelocity(*in.odometry, win.t0_us, win.t1_us) : Eigen::Vector3d::Zero();
    cv::Mat depth;
    if (translate && in.depth) {
      // Depth frames are prepared once per frame (45 Hz), not per window: timed apart.
      const auto d0 = Clock::now();
      auto d = in.depth->at(win.t0_us);
      if (!d.ok()) return d.status();
      depth = *d;
      win.depth_ms = Ms(d0, Clock::now());
    }
    warper.Warp(ev, win.t0_us, omega, vel, depth, translate, &warped);
    const auto c1 = Clock::now();
    cv::Rect active;
    if (p.method == ObstacleMethod::kMreq)
      MreqImage(warped, w, h, p.queue_k, win.t0_us, &t_image, &queue, &active);
    else
      TimeImage(warped, w, h, win.t0_us, &t_image, &counts, &active);
    NormaliseAndThreshold(t_image, active, &thr);
    const auto c2 = Clock::now();
    if (p.method == ObstacleMethod::kFalanga) {
      // Cluster the pixels that passed the threshold; the largest cluster is the obstacle.
      pts.clear();
      for (int y = 0; y < h; ++y) {
        const uint8_t* row = thr.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x)
          if (row[x] > 0) pts.push_back({x, y});
      }
      const auto& labels = dbscan.Run(pts, p.dbscan);
      std::vector<int> sizes(static_cast<size_t>(dbscan.clusters()), 0);
      for (int32_t l : labels)
        if (l >= 0) ++sizes[static_cast<size_t>(l)];
      const auto best = std::max_element(sizes.begin(), sizes.end());
      const auto c3 = Clock::now();
      if (best != sizes.end()) {
        const int32_t id = static_cast<int32_t>(best - sizes.begin());
        int x0 = w, y0 = h, x1 = -1, y1 = -1;
        for (size_t i = 0; i < pts.size(); ++i)
          if (labels[i] == id) x0 = std::min(x0, pts[i].x), y0 = std::min(y0, pts[i].y), x1 = std::max(x1, pts[i].x), y1 = std::max(y1, pts[i].y);
        const cv::Rect2d b(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
        if (b.area() >= p.min_roi_area_px) win.box = b;
      }
      const auto c4 = Clock::now();
      win.filter_ms = Ms(c2, c3);
      win.detect_ms = Ms(c3, c4);
      if (in.keep_images) win.image = thr.clone();
    } else {
      Denoise(thr, p.mean_filter, p.opening, active, &filters, &img);
      const auto c3 = Clock::now();
      win.box = MomentsRoi(img, p.moment_iterations, p.min_roi_area_px);
      if (win.box && p.min_contrast > 0 && !(RoiContrast(img, *win.box) >= p.min_contrast)) win.box.reset();
      const auto c4 = Clock::now();
      win.filter_ms = Ms(c2, c3);
      win.detect_ms = Ms(c3, c4);
      if (in.keep_images) win.image = img.clone();
    }
    win.compensation_ms = Ms(c0, c1) - win.depth_ms;
    win.image_ms = Ms(c1, c2);
    win.total_ms = win.compensation_ms + win.image_ms + win.filter_ms + win.detect_ms;
    detected = win.box.has_value();
    out.push_back(std::move(win));
  }
  progress.report(1.0, "detecting obstacles");
  return out;
}

}  // namespace saccade::detect
