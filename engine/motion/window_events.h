// The events of one estimation window, ready for motion models: undistorted and
// normalised coordinates, time relative to the window's reference time, in
// structure-of-arrays form so warping loops stream through memory.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/camera_model.h"
#include "engine/core/event_span.h"

namespace saccade::motion {

// Nearest integer (halves round up), without a libm call.
inline int RoundToInt(double v) {
  const double s = v + 0.5;
  const int i = static_cast<int>(s);
  return (s < i) ? i - 1 : i;
}

// Integer pixel rectangle [x0, x1) x [y0, y1).
struct PixelRoi {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool contains(double u, double v) const { return u >= x0 && u < x1 && v >= y0 && v < y1; }
  // The rectangle clipped to [0, w) x [0, h).
  PixelRoi clipped(int w, int h) const;
  // The rectangle grown by `margin` pixels on every side.
  PixelRoi grown(int margin) const { return {x0 - margin, y0 - margin, x1 + margin, y1 + margin}; }
};

// Pinhole intrinsics of the undistorted pixel frame: pixel = f * normalised + c.
struct PixelFrame {
  double fx = 1, fy = 1, cx = 0, cy = 0;
  // Without a camera: unit focal length, principal point at the image centre.
  static PixelFrame ImageCentre(int width, int height) { return {1, 1, (width - 1) / 2.0, (height - 1) / 2.0}; }
  static PixelFrame Of(const CameraModel& cam) { return {cam.fx(), cam.fy(), cam.cx(), cam.cy()}; }
};

// Per-pixel normalised coordinates of a camera (undistortion done once per pixel).
// Copies share the table, which is never changed after construction: a copy per
// run or per estimate (TtcInputs holds one) does not copy 8 bytes per pixel.
class Undistorter {
 public:
  Undistorter() = default;
  explicit Undistorter(const CameraModel& cam);  // distorted camera: a lookup table
  Undistorter(int width, int height, const PixelFrame& frame);  // ideal camera: no table
  const PixelFrame& frame() const { return frame_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // Normalised coordinates of the pixel (x, y) (which must be inside the image).
  Eigen::Vector2f normalised(int x, int y) const {
    if (!table_)
      return {static_cast<float>((x - frame_.cx) / frame_.fx), static_cast<float>((y - frame_.cy) / frame_.fy)};
    return (*table_)[static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)];
  }

 private:
  PixelFrame frame_;
  int width_ = 0, height_ = 0;
  std::shared_ptr<const std::vector<Eigen::Vector2f>> table_;
};

struct WindowEvents {
  PixelFrame frame;
  int64_t t_ref_us = 0;        // reference time: the warps carry every event to it
  double span_s = 0;           // last minus first event time
  int image_width = 0, image_height = 0;
  std::vector<float> x, y;     // normalised undistorted coordinates
  std::vector<float> dt;       // t_ref - t_k, seconds
  std::vector<int8_t> polarity;  // +1 ON, -1 OFF
  // The nearest pixel of the undistorted position (-1 outside 0..65534), for the
  // per-pixel images (time surfaces, event buckets) without float math per event.
  std::vector<int16_t> col, row;

  size_t size() const { return x.size(); }
  void clear();
  void reserve(size_t n);
  // Appends an event; its pixel is rounded from the frame (set frame first).
  void push(const Eigen::Vector2f& xy, float dt_s, int8_t pol) {
    x.push_back(xy.x()); y.push_back(xy.y()); dt.push_back(dt_s); polarity.push_back(pol);
    col.push_back(PixelIndex(frame.fx * xy.x() + frame.cx));
    row.push_back(PixelIndex(frame.fy * xy.y() + frame.cy));
  }
  static int16_t PixelIndex(double p) {
    const int i = RoundToInt(p);
    return (i < 0 || i > 32767) ? int16_t{-1} : static_cast<int16_t>(i);
  }
  // Undistorted pixel position of event k.
  Eigen::Vector2d pixel(size_t k) const { return {frame.fx * x[k] + frame.cx, frame.fy * y[k] + frame.cy}; }
};

// Reorders the events by their (undistorted, rounded) image row, keeping the time
// order inside each row: every per-pixel pass over a window then touches memory
// row by row instead of at random, which on small caches is several times faster.
void SortByRow(WindowEvents* events);

// All events of `span`, referenced to t_ref_us (default: the midpoint of the span),
// sorted by row (SortByRow).
WindowEvents MakeWindow(const EventSpan& span, const Undistorter& und, int64_t t_ref_us = INT64_MIN);

}  // namespace saccade::motion
