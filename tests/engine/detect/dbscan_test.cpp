// Grid DBSCAN against a brute-force O(n^2) DBSCAN with the same border rule.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "engine/detect/dbscan.h"

namespace saccade::detect {
namespace {

// Textbook DBSCAN: core = at least min_pts points within eps (itself included);
// clusters = components of core points linked within eps; a border point takes
// the cluster of its nearest core point (lowest index on ties).
std::vector<int> BruteForce(const std::vector<PixelXY>& pts, const DbscanParams& p, std::vector<uint8_t>* core) {
  const size_t n = pts.size();
  auto d2 = [&](size_t a, size_t b) {
    const double dx = pts[a].x - pts[b].x, dy = pts[a].y - pts[b].y;
    return dx * dx + dy * dy;
  };
  const double e2 = p.eps * p.eps;
  core->assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    int c = 0;
    for (size_t j = 0; j < n; ++j) c += d2(i, j) <= e2;
    (*core)[i] = c >= p.min_pts;
  }
  std::vector<int> label(n, -1);
  int next = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(*core)[i] || label[i] >= 0) continue;
    std::vector<size_t> stack{i};
    label[i] = next;
    while (!stack.empty()) {
      const size_t a = stack.back();
      stack.pop_back();
      for (size_t j = 0; j < n; ++j)
        if ((*core)[j] && label[j] < 0 && d2(a, j) <= e2) label[j] = next, stack.push_back(j);
    }
    ++next;
  }
  for (size_t i = 0; i < n; ++i) {
    if ((*core)[i]) continue;
    double best = e2 + 1;
    for (size_t j = 0; j < n; ++j)
      if ((*core)[j] && d2(i, j) <= e2 && d2(i, j) < best) best = d2(i, j), label[i] = label[j];
  }
  return label;
}

std::vector<PixelXY> RandomBlobs(std::mt19937& rng, int w, int h, int blobs, int per_blob, int noise) {
  std::set<std::pair<int, int>> seen;
  std::vector<PixelXY> pts;
  std::uniform_int_distribution<int> X(0, w - 1), Y(0, h - 1);
  std::normal_distribution<double> N(0, 1);
  auto add = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h || !seen.insert({x, y}).second) return;
    pts.push_back({x, y});
  };
  for (int b = 0; b < blobs; ++b) {
    const int cx = X(rng), cy = Y(rng);
    const double s = 3 + 12 * std::uniform_real_distribution<double>(0, 1)(rng);
    for (int k = 0; k < per_blob; ++k) add(cx + static_cast<int>(std::lround(s * N(rng))), cy + static_cast<int>(std::lround(s * N(rng))));
  }
  for (int k = 0; k < noise; ++k) add(X(rng), Y(rng));
  std::shuffle(pts.begin(), pts.end(), rng);
  return pts;
}

TEST(DbscanTest, MatchesBruteForceOnRandomScenes) {
  std::mt19937 rng(7);
  PixelDbscan db(160, 120);
  for (int trial = 0; trial < 40; ++trial) {
    DbscanParams p;
    p.eps = std::vector<double>{20, 5, 7.5, 1, 1.5, 12}[static_cast<size_t>(trial % 6)];
    p.min_pts = 1 + trial % 12;
    const auto pts = RandomBlobs(rng, 160, 120, 1 + trial % 6, 60 + 10 * trial, 40 + trial * 3);
    std::vector<uint8_t> core;
    const auto ref = BruteForce(pts, p, &core);
    const auto& got = db.Run(pts, p);
    ASSERT_EQ(got.size(), ref.size());
    EXPECT_EQ(db.core(), core) << "trial " << trial;
    // Same numbering rule (first core point in input order), so labels are equal outright.
    for (size_t i = 0; i < pts.size(); ++i)
      ASSERT_EQ(got[i], ref[i]) << "trial " << trial << " point " << i << " (" << pts[i].x << "," << pts[i].y << ") eps "
                                << p.eps << " minPts " << p.min_pts;
  }
}

TEST(DbscanTest, EpsIsInclusiveAndCountsThePointItself) {
  PixelDbscan db(100, 100);
  // Two points exactly eps apart with min_pts 2: both core, one cluster.
  std::vector<PixelXY> pts = {{10, 10}, {22, 26}};  // distance 20
  const auto& l = db.Run(pts, {20, 2});
  EXPECT_EQ(db.clusters(), 1);
  EXPECT_EQ(l[0], 0);
  EXPECT_EQ(l[1], 0);
  // Just beyond: noise.
  pts[1] = {22, 27};
  const auto& l2 = db.Run(pts, {20, 2});
  EXPECT_EQ(db.clusters(), 0);
  EXPECT_EQ(l2[0], -1);
  // min_pts 1: every point is its own core.
  db.Run(pts, {20, 1});
  EXPECT_EQ(db.clusters(), 2);
}

TEST(DbscanTest, ChainsAcrossCellsAndBorderPointsJoinTheNearestCore) {
  PixelDbscan db(200, 50);
  std::vector<PixelXY> pts;
  for (int x = 0; x < 190; x += 4) pts.push_back({x, 10});  // a dotted line 4 px apart
  pts.push_back({192, 10});                                   // 4 px past the last one
  const auto& l = db.Run(pts, {4.0, 3});
  EXPECT_EQ(db.clusters(), 1);
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(l[i], 0) << i;
  EXPECT_FALSE(db.core().back());  // one neighbour only: a border point
}

TEST(DbscanTest, EventFramesGiveOneBoxPerBlob) {
  std::vector<Event> ev;
  for (int k = 0; k < 3; ++k)
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 20; ++x)
        if ((x + y) % 2 == 0) ev.emplace_back(1000 + x + y, static_cast<uint16_t>(40 + 150 * k + x), static_cast<uint16_t>(100 + y), 1);
  ev.emplace_back(5000, 600, 400, 0);  // a lone noise event
  EventClusterer ec(640, 480);
  const auto boxes = ec.Run(EventSpan(ev.data(), ev.size()), {});
  ASSERT_EQ(boxes.size(), 3u);
  std::map<int, ClusterBox> by_x;
  for (const auto& b : boxes) by_x[b.x0] = b;
  int k = 0;
  for (const auto& [x0, b] : by_x) {
    EXPECT_EQ(b.x0, 40 + 150 * k);
    EXPECT_EQ(b.y0, 100);
    EXPECT_EQ(b.x1, 40 + 150 * k + 19);
    EXPECT_EQ(b.y1, 129);
    EXPECT_EQ(b.pixels, 300);
    EXPECT_EQ(b.events, 300);
    ++k;
  }
  // The workspace is clean for the next window: the same input, the same boxes.
  const auto again = ec.Run(EventSpan(ev.data(), ev.size()), {});
  ASSERT_EQ(again.size(), 3u);
  EXPECT_EQ(again[0].events, 300);
  // min_events 2: no pixel has two events.
  EventClusterParams p;
  p.min_events = 2;
  EXPECT_TRUE(ec.Run(EventSpan(ev.data(), ev.size()), p).empty());
}

TEST(DbscanTest, SplittingCutsBlobsJoinedThroughAFewEvents) {
  // Two 20 x 30 blobs 15 px apart, joined by a one-pixel bridge: eps 20 makes them one cluster.
  std::vector<Event> ev;
  for (int blob = 0; blob < 2; ++blob)
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 20; ++x) ev.emplace_back(1000, static_cast<uint16_t>(100 + 35 * blob + x), static_cast<uint16_t>(50 + y), 1);
  for (int x = 120; x < 135; ++x) ev.emplace_back(1000, static_cast<uint16_t>(x), 60, 1);
  std::sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t_us < b.t_us; });
  EventClusterer ec(320, 240);
  EventClusterParams p;
  EXPECT_EQ(ec.Run(EventSpan(ev.data(), ev.size()), p).size(), 1u);
  // Columns 120-134 hold 1 pixel each against a mean of 1215 / 55 = 22: a gap of 15 columns.
  p.split_gap_px = 3;
  auto boxes = ec.Run(EventSpan(ev.data(), ev.size()), p);
  ASSERT_EQ(boxes.size(), 2u);
  std::sort(boxes.begin(), boxes.end(), [](const ClusterBox& a, const ClusterBox& b) { return a.x0 < b.x0; });
  // The cut falls in the middle of the gap (x = 127): each blob keeps half the bridge.
  EXPECT_EQ(boxes[0].x0, 100);
  EXPECT_EQ(boxes[0].x1, 126);
  EXPECT_EQ(boxes[1].x0, 127);
  EXPECT_EQ(boxes[1].x1, 154);
  EXPECT_EQ(boxes[0].y0, 50);
  EXPECT_EQ(boxes[0].y1, 79);
  EXPECT_EQ(boxes[0].pixels + boxes[1].pixels, 1215);
  // A gap narrower than split_gap_px is no gap.
  p.split_gap_px = 16;
  EXPECT_EQ(ec.Run(EventSpan(ev.data(), ev.size()), p).size(), 1u);
  // Two levels: the whole cluster and its parts.
  p.split_gap_px = 3;
  p.split_keep_whole = true;
  boxes = ec.Run(EventSpan(ev.data(), ev.size()), p);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_EQ(boxes[0].pixels, 1215);  // largest first
  EXPECT_EQ(boxes[0].x0, 100);
  EXPECT_EQ(boxes[0].x1, 154);
}

}  // namespace
}  // namespace saccade::detect
