// DBSCAN of the active pixels of an event frame, as paper 001 clusters events
// into region proposals (eps 20 px, minPts 10). Exact DBSCAN on integer pixel
// positions, accelerated by the grid the pixels lie on:
//  - a point is core when at least min_pts active pixels (itself included) lie
//    within eps, counted row by row from per-row prefix sums (O(eps) per point);
//  - cells of side floor(eps / sqrt 2) + 1 hold points that are all within eps
//    of each other, so a cell's core points form one cluster, and two cells
//    join when some pair of their core points is within eps (again tested row
//    by row on prefix sums of the core pixels);
//  - a non-core point within eps of a core point is a border point and takes
//    the cluster of its nearest core point (the lowest index on ties), which
//    makes the result independent of the input order; others are noise (-1).
// Clusters are numbered by the first of their core points in the input order.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/event_span.h"

namespace saccade::detect {

struct DbscanParams {
  double eps = 20.0;  // neighbourhood radius, pixels (inclusive)
  int min_pts = 10;   // neighbours, the point itself included, for a core point
};

struct PixelXY {
  int32_t x = 0, y = 0;
};

// Reusable workspace for one image size; Run() does not allocate once warm.
class PixelDbscan {
 public:
  PixelDbscan(int width, int height);
  // `points` are distinct pixels inside the image. Returns one label per point.
  const std::vector<int32_t>& Run(const std::vector<PixelXY>& points, const DbscanParams& p);
  int clusters() const { return clusters_; }
  const std::vector<uint8_t>& core() const { return is_core_; }

 private:
  // Points (or core points) of row y in [x0, x1]; rows without points are never read.
  int RowCount(const std::vector<uint16_t>& prefix, int y, int x0, int x1) const;
  void FillPrefix(uint16_t* row, const int32_t* xs, size_t count) const;
  int Find(int c);

  int w_, h_;
  std::vector<uint16_t> occ_prefix_, core_prefix_;  // (w + 1) per row: points with x' < x
  std::vector<int32_t> row_start_;                  // points by row, each row sorted by x
  std::vector<int32_t> row_points_, row_x_, row_core_x_;
  std::vector<int32_t> half_width_;                // largest dx with dx^2 + dy^2 <= eps^2, per dy
  std::vector<uint8_t> is_core_;
  std::vector<int32_t> labels_;
  std::vector<int32_t> cell_start_, cell_points_, parent_, cell_label_;
  int clusters_ = 0;
};

struct ClusterBox {
  int32_t cluster = 0;
  int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive pixel bounds
  int32_t pixels = 0;                      // active pixels in the cluster
  int64_t events = 0;                      // events on those pixels
  double width() const { return x1 - x0 + 1; }
  double height() const { return y1 - y0 + 1; }
};

// Event frames to clusters: pixels with at least `min_events` events in the
// window are active; their DBSCAN clusters become boxes with at least
// `min_pixels` pixels, largest first.
struct EventClusterParams {
  DbscanParams dbscan;
  int min_events = 1;
  int min_pixels = 10;
  // Splitting heuristic (0 = off, paper 001's plain DBSCAN): a cluster is cut
  // where, along x or along y, at least `split_gap_px` consecutive columns
  // (rows) hold less than `split_fraction` of the cluster's mean per column
  // (row), recursively (an XY cut). Objects side by side that eps joins through
  // a few stray events come apart this way.
  int split_gap_px = 0;
  double split_fraction = 0.1;
  // Also keep the whole cluster when it was cut (proposals at two levels, for
  // objects that overlap in the image and so cannot be cut apart).
  bool split_keep_whole = false;
};

class EventClusterer {
 public:
  EventClusterer(int width, int height);
  std::vector<ClusterBox> Run(const EventSpan& window, const EventClusterParams& p);
  const std::vector<PixelXY>& active() const { return active_; }
  const std::vector<int32_t>& labels() const { return *labels_; }

 private:
  int w_, h_;
  std::vector<uint16_t> count_;
  std::vector<PixelXY> active_;
  std::vector<uint16_t> active_events_;
  PixelDbscan dbscan_;
  const std::vector<int32_t>* labels_ = nullptr;
};

struct ClusterPixel {
  int32_t x = 0, y = 0;
  uint16_t events = 0;
};
// The XY cut of one cluster's pixels (EventClusterParams::split_gap_px): the
// boxes of its parts with at least min_pixels pixels each, tagged `cluster`.
std::vector<ClusterBox> SplitCluster(std::vector<ClusterPixel> pixels, int32_t cluster, const EventClusterParams& p);

}  // namespace saccade::detect
