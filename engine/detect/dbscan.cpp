#include "engine/detect/dbscan.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/core/check.h"

namespace saccade::detect {

PixelDbscan::PixelDbscan(int width, int height)
    : w_(width), h_(height),
      occ_prefix_(static_cast<size_t>(width + 1) * static_cast<size_t>(height), 0),
      core_prefix_(occ_prefix_.size(), 0) {
  SACCADE_CHECK(width > 0 && height > 0 && width < 65535);
}

int PixelDbscan::RowCount(const std::vector<uint16_t>& prefix, int y, int x0, int x1) const {
  if (y < 0 || y >= h_ || row_start_[static_cast<size_t>(y)] == row_start_[static_cast<size_t>(y) + 1]) return 0;
  x0 = std::max(x0, 0), x1 = std::min(x1, w_ - 1);
  if (x0 > x1) return 0;
  const uint16_t* row = prefix.data() + static_cast<size_t>(y) * static_cast<size_t>(w_ + 1);
  return row[x1 + 1] - row[x0];
}

void PixelDbscan::FillPrefix(uint16_t* row, const int32_t* xs, size_t count) const {
  uint16_t c = 0;
  int pos = 0;
  for (size_t k = 0; k < count; ++k) {
    std::fill(row + pos, row + xs[k] + 1, c);
    pos = xs[k] + 1;
    ++c;
  }
  std::fill(row + pos, row + w_ + 1, c);
}

int PixelDbscan::Find(int c) {
  while (parent_[static_cast<size_t>(c)] != c) {
    parent_[static_cast<size_t>(c)] = parent_[static_cast<size_t>(parent_[static_cast<size_t>(c)])];
    c = parent_[static_cast<size_t>(c)];
  }
  return c;
}

const std::vector<int32_t>& PixelDbscan::Run(const std::vector<PixelXY>& pts, const DbscanParams& p) {
  const size_t n = pts.size();
  const size_t stride = static_cast<size_t>(w_ + 1);
  labels_.assign(n, -1);
  is_core_.assign(n, 0);
  clusters_ = 0;
  if (n == 0) return labels_;
  const double eps2 = p.eps * p.eps;
  const int R = static_cast<int>(std::floor(p.eps));
  half_width_.resize(static_cast<size_t>(R + 1));
  for (int dy = 0; dy <= R; ++dy) {
    int dx = static_cast<int>(std::floor(std::sqrt(std::max(0.0, eps2 - double(dy) * dy))));
    while (double(dx + 1) * (dx + 1) + double(dy) * dy <= eps2) ++dx;
    while (dx > 0 && double(dx) * dx + double(dy) * dy > eps2) --dx;
    half_width_[static_cast<size_t>(dy)] = dx;
  }

  // Points by row (counting sort), each row by x.
  row_start_.assign(static_cast<size_t>(h_) + 2, 0);
  for (size_t i = 0; i < n; ++i) {
    SACCADE_CHECK(pts[i].x >= 0 && pts[i].x < w_ && pts[i].y >= 0 && pts[i].y < h_);
    ++row_start_[static_cast<size_t>(pts[i].y) + 2];
  }
  for (int y = 0; y < h_; ++y) row_start_[static_cast<size_t>(y) + 2] += row_start_[static_cast<size_t>(y) + 1];
  row_points_.resize(n);
  for (size_t i = 0; i < n; ++i) row_points_[static_cast<size_t>(row_start_[static_cast<size_t>(pts[i].y) + 1]++)] = static_cast<int32_t>(i);
  row_start_.pop_back();  // row_start_[y] .. row_start_[y + 1] now hold row y
  row_x_.resize(n);
  const auto by_x = [&](int32_t u, int32_t v) { return pts[static_cast<size_t>(u)].x < pts[static_cast<size_t>(v)].x; };
  for (int y = 0; y < h_; ++y) {
    const auto b = row_points_.begin() + row_start_[static_cast<size_t>(y)];
    const auto e = row_points_.begin() + row_start_[static_cast<size_t>(y) + 1];
    if (b == e) continue;
    if (!std::is_sorted(b, e, by_x)) std::sort(b, e, by_x);
    for (auto it = b; it != e; ++it) row_x_[static_cast<size_t>(it - row_points_.begin())] = pts[static_cast<size_t>(*it)].x;
    FillPrefix(occ_prefix_.data() + static_cast<size_t>(y) * stride, row_x_.data() + row_start_[static_cast<size_t>(y)],
               static_cast<size_t>(e - b));
  }

  // Core points: count the disc row by row, centre first, stopping at min_pts.
  for (size_t i = 0; i < n; ++i) {
    const int x = pts[i].x, y = pts[i].y;
    int32_t count = RowCount(occ_prefix_, y, x - half_width_[0], x + half_width_[0]);
    for (int dy = 1; dy <= R && count < p.min_pts; ++dy) {
      const int hw = half_width_[static_cast<size_t>(dy)];
      count += RowCount(occ_prefix_, y - dy, x - hw, x + hw) + RowCount(occ_prefix_, y + dy, x - hw, x + hw);
    }
    is_core_[i] = count >= p.min_pts;
  }
  for (int y = 0; y < h_; ++y) {
    const int32_t b = row_start_[static_cast<size_t>(y)], e = row_start_[static_cast<size_t>(y) + 1];
    if (b == e) continue;
    row_core_x_.clear();
    for (int32_t k = b; k < e; ++k)
      if (is_core_[static_cast<size_t>(row_points_[static_cast<size_t>(k)])]) row_core_x_.push_back(row_x_[static_cast<size_t>(k)]);
    FillPrefix(core_prefix_.data() + static_cast<size_t>(y) * stride, row_core_x_.data(), row_core_x_.size());
  }

  // Core points by cell.
  const int cs = static_cast<int>(std::floor(p.eps / std::sqrt(2.0))) + 1;
  const int gw = (w_ + cs - 1) / cs, gh = (h_ + cs - 1) / cs;
  const size_t cells = static_cast<size_t>(gw) * static_cast<size_t>(gh);
  cell_start_.assign(cells + 1, 0);
  auto cell_of = [&](const PixelXY& q) { return static_cast<size_t>(q.y / cs) * static_cast<size_t>(gw) + static_cast<size_t>(q.x / cs); };
  for (size_t i = 0; i < n; ++i)
    if (is_core_[i]) ++cell_start_[cell_of(pts[i]) + 1];
  for (size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_points_.resize(static_cast<size_t>(cell_start_[cells]));
  {
    std::vector<int32_t>& fill = cell_label_;  // reused as a write cursor
    fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (size_t i = 0; i < n; ++i)
      if (is_core_[i]) cell_points_[static_cast<size_t>(fill[cell_of(pts[i])]++)] = static_cast<int32_t>(i);
  }
  parent_.resize(cells);
  for (size_t c = 0; c < cells; ++c) parent_[c] = static_cast<int32_t>(c);

  // Join neighbouring cells that hold a pair of core points within eps.
  const int K = static_cast<int>(std::ceil(p.eps / cs)) + 1;
  std::vector<std::pair<int, int>> offsets;
  for (int dy = 0; dy <= K; ++dy)
    for (int dx = -K; dx <= K; ++dx) {
      if (dy == 0 && dx <= 0) continue;
      const double mx = std::max(0, (std::abs(dx) - 1) * cs + 1), my = std::max(0, (dy - 1) * cs + 1);
      if (mx * mx + my * my <= eps2) offsets.emplace_back(dx, dy);
    }
  auto touches = [&](int ca, int bx, int by) {
    const int x0 = bx * cs, y0 = by * cs, x1 = std::min(x0 + cs - 1, w_ - 1), y1 = std::min(y0 + cs - 1, h_ - 1);
    for (int32_t k = cell_start_[static_cast<size_t>(ca)]; k < cell_start_[static_cast<size_t>(ca) + 1]; ++k) {
      const PixelXY& a = pts[static_cast<size_t>(cell_points_[static_cast<size_t>(k)])];
      for (int y = std::max(y0, a.y - R); y <= std::min(y1, a.y + R); ++y) {
        const int hw = half_width_[static_cast<size_t>(std::abs(y - a.y))];
        if (RowCount(core_prefix_, y, std::max(x0, a.x - hw), std::min(x1, a.x + hw)) > 0) return true;
      }
    }
    return false;
  };
  for (int cy = 0; cy < gh; ++cy)
    for (int cx = 0; cx < gw; ++cx) {
      const int ca = cy * gw + cx;
      if (cell_start_[static_cast<size_t>(ca)] == cell_start_[static_cast<size_t>(ca) + 1]) continue;
      for (const auto& [dx, dy] : offsets) {
        const int bx = cx + dx, by = cy + dy;
        if (bx < 0 || bx >= gw || by >= gh) continue;
        const int cb = by * gw + bx;
        if (cell_start_[static_cast<size_t>(cb)] == cell_start_[static_cast<size_t>(cb) + 1]) continue;
        const int ra = Find(ca), rb = Find(cb);
        if (ra == rb) continue;
        if (touches(ca, bx, by)) parent_[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
      }
    }

  // Cluster ids in the order of each cluster's first core point.
  cell_label_.assign(cells, -1);
  for (size_t i = 0; i < n; ++i) {
    if (!is_core_[i]) continue;
    int32_t& l = cell_label_[static_cast<size_t>(Find(static_cast<int>(cell_of(pts[i]))))];
    if (l < 0) l = clusters_++;
    labels_[i] = l;
  }
  // Border points: the cluster of the nearest core point within eps.
  for (size_t i = 0; i < n; ++i) {
    if (is_core_[i]) continue;
    const int x = pts[i].x, y = pts[i].y;
    double best = eps2 + 1;
    int32_t best_idx = -1;
    for (int dy = 0; dy <= R; ++dy) {
      if (double(dy) * dy > best) break;
      const int hw = half_width_[static_cast<size_t>(dy)];
      for (int s = (dy == 0 ? 1 : -1); s <= 1; s += 2) {
        const int yy = y + s * dy;
        if (RowCount(core_prefix_, yy, x - hw, x + hw) == 0) continue;
        const int32_t* xs = row_x_.data();
        const int32_t* end = xs + row_start_[static_cast<size_t>(yy) + 1];
        for (const int32_t* q = std::lower_bound(xs + row_start_[static_cast<size_t>(yy)], end, x - hw); q != end && *q <= x + hw; ++q) {
          const int32_t j = row_points_[static_cast<size_t>(q - xs)];
          if (!is_core_[static_cast<size_t>(j)]) continue;
          const int xx = *q;
          const double d2 = double(xx - x) * (xx - x) + double(dy) * dy;
          if (d2 < best || (d2 == best && j < best_idx)) best = d2, best_idx = j;
        }
      }
    }
    if (best_idx >= 0) labels_[i] = labels_[static_cast<size_t>(best_idx)];
  }

  return labels_;
}

EventClusterer::EventClusterer(int width, int height)
    : w_(width), h_(height), count_(static_cast<size_t>(width) * static_cast<size_t>(height), 0), dbscan_(width, height) {}

std::vector<ClusterBox> EventClusterer::Run(const EventSpan& window, const EventClusterParams& p) {
  // Events per pixel; active pixels listed in raster order so that the result
  // does not depend on the order of the events.
  for (const Event& e : window) {
    if (e.x >= w_ || e.y >= h_) continue;
    uint16_t& c = count_[static_cast<size_t>(e.y) * static_cast<size_t>(w_) + e.x];
    if (c < 65535) ++c;
  }
  active_.clear();
  active_events_.clear();
  const uint16_t threshold = static_cast<uint16_t>(std::clamp(p.min_events, 1, 65535));
  for (int y = 0; y < h_; ++y) {
    uint16_t* row = count_.data() + static_cast<size_t>(y) * static_cast<size_t>(w_);
    int x = 0;
    for (; x < w_; ++x) {
      // Most pixels saw no event: skip four at a time.
      if (x % 4 == 0 && x + 4 <= w_) {
        uint64_t quad;
        std::memcpy(&quad, row + x, sizeof quad);
        if (quad == 0) {
          x += 3;
          continue;
        }
      }
      if (row[x] == 0) continue;
      if (row[x] >= threshold) {
        active_.push_back({x, y});
        active_events_.push_back(row[x]);
      }
      row[x] = 0;
    }
  }
  labels_ = &dbscan_.Run(active_, p.dbscan);
  std::vector<ClusterBox> boxes(static_cast<size_t>(dbscan_.clusters()));
  for (size_t c = 0; c < boxes.size(); ++c) boxes[c] = {static_cast<int32_t>(c), w_, h_, -1, -1, 0, 0};
  for (size_t i = 0; i < active_.size(); ++i) {
    const int32_t l = (*labels_)[i];
    if (l < 0) continue;
    ClusterBox& b = boxes[static_cast<size_t>(l)];
    const PixelXY& q = active_[i];
    b.x0 = std::min(b.x0, q.x), b.y0 = std::min(b.y0, q.y), b.x1 = std::max(b.x1, q.x), b.y1 = std::max(b.y1, q.y);
    ++b.pixels;
    b.events += active_events_[i];
  }
  boxes.erase(std::remove_if(boxes.begin(), boxes.end(), [&](const ClusterBox& b) { return b.pixels < p.min_pixels; }),
              boxes.end());
  if (p.split_gap_px > 0) {
    std::vector<std::vector<ClusterPixel>> members(static_cast<size_t>(dbscan_.clusters()));
    for (size_t i = 0; i < active_.size(); ++i)
      if ((*labels_)[i] >= 0) members[static_cast<size_t>((*labels_)[i])].push_back({active_[i].x, active_[i].y, active_events_[i]});
    std::vector<ClusterBox> split;
    for (const ClusterBox& b : boxes) {
      auto parts = SplitCluster(std::move(members[static_cast<size_t>(b.cluster)]), b.cluster, p);
      if (p.split_keep_whole && parts.size() > 1) split.push_back(b);
      split.insert(split.end(), parts.begin(), parts.end());
    }
    boxes = std::move(split);
  }
  std::stable_sort(boxes.begin(), boxes.end(), [](const ClusterBox& a, const ClusterBox& b) { return a.pixels > b.pixels; });
  return boxes;
}

namespace {

ClusterBox BoxOf(const ClusterPixel* b, const ClusterPixel* e, int32_t cluster) {
  ClusterBox box{cluster, INT32_MAX, INT32_MAX, INT32_MIN, INT32_MIN, 0, 0};
  for (const ClusterPixel* q = b; q != e; ++q) {
    box.x0 = std::min(box.x0, q->x), box.y0 = std::min(box.y0, q->y);
    box.x1 = std::max(box.x1, q->x), box.y1 = std::max(box.y1, q->y);
    ++box.pixels;
    box.events += q->events;
  }
  return box;
}

// Cuts [b, e) at the gaps along x or y and recurses into the parts.
void Cut(ClusterPixel* b, ClusterPixel* e, int32_t cluster, const EventClusterParams& p, int depth,
         std::vector<ClusterBox>* out) {
  const ClusterBox box = BoxOf(b, e, cluster);
  if (box.pixels < p.min_pixels) return;
  for (int axis = 0; axis < 2 && depth < 8; ++axis) {
    const int32_t lo = axis == 0 ? box.x0 : box.y0, n = (axis == 0 ? box.x1 : box.y1) - lo + 1;
    if (n < 2 * p.split_gap_px + 2) continue;
    std::vector<int32_t> hist(static_cast<size_t>(n), 0);
    for (const ClusterPixel* q = b; q != e; ++q) ++hist[static_cast<size_t>((axis == 0 ? q->x : q->y) - lo)];
    const double thr = p.split_fraction * box.pixels / n;
    // Cut positions: the middle of each interior run of sparse columns long enough.
    std::vector<int32_t> cuts;
    for (int32_t i = 0; i < n;) {
      if (hist[static_cast<size_t>(i)] > thr) {
        ++i;
        continue;
      }
      int32_t j = i;
      while (j < n && hist[static_cast<size_t>(j)] <= thr) ++j;
      if (i > 0 && j < n && j - i >= p.split_gap_px) cuts.push_back(lo + (i + j) / 2);
      i = j;
    }
    if (cuts.empty()) continue;
    auto key = [axis](const ClusterPixel& q) { return axis == 0 ? q.x : q.y; };
    std::sort(b, e, [&](const ClusterPixel& a, const ClusterPixel& c) { return key(a) < key(c); });
    ClusterPixel* start = b;
    for (size_t k = 0; k <= cuts.size(); ++k) {
      ClusterPixel* stop = k < cuts.size() ? std::partition_point(start, e, [&](const ClusterPixel& q) { return key(q) < cuts[k]; }) : e;
      if (stop > start) Cut(start, stop, cluster, p, depth + 1, out);
      start = stop;
    }
    return;
  }
  out->push_back(box);
}

}  // namespace

std::vector<ClusterBox> SplitCluster(std::vector<ClusterPixel> pixels, int32_t cluster, const EventClusterParams& p) {
  std::vector<ClusterBox> out;
  if (pixels.empty()) return out;
  if (p.split_gap_px <= 0) {
    out.push_back(BoxOf(pixels.data(), pixels.data() + pixels.size(), cluster));
    return out;
  }
  Cut(pixels.data(), pixels.data() + pixels.size(), cluster, p, 0, &out);
  return out;
}

}  // namespace saccade::detect
