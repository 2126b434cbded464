// The event simulator's tiled steps: each tile of the image rendered at its own
// times (see event_simulator.h).
#include <algorithm>
#include <cmath>
#include <functional>
#include <future>
#include <limits>
#include <map>

#include "engine/core/parallel.h"
#include "engine/core/prefetch.h"
#include "engine/core/small_copy.h"
#include "engine/sim/event_pixels.h"
#include "engine/sim/event_simulator.h"
#include "engine/sim/ranked_floats.h"

namespace saccade::sim {

namespace {

// Loops over a list of tiles ask for their memory a few rows ahead: this walks the
// rows of tiles list[i0, i1) in the loops' order and calls fetch(rect, y) for each,
// kRowsAhead rows ahead of the row the loop is at (due tiles lie scattered over the
// image, where the hardware prefetcher does not follow).
constexpr int kRowsAhead = 3;

template <typename F>
class RowsAhead {
 public:
  RowsAhead(const TileMask& m, const std::vector<size_t>& list, size_t i0, size_t i1, int width,
            int height, F fetch)
      : m_(m),
        list_(list),
        i_(i0),
        i1_(i1),
        width_(width),
        height_(height),
        fetch_(std::move(fetch)) {
    if (i_ < i1_) r_ = m_.rect(list_[i_], width_, height_), y_ = r_.y0;
    for (int k = 0; k < kRowsAhead; ++k) step();
  }
  // Called as the loop starts a row: fetches the row kRowsAhead further on.
  void step() {
    while (i_ < i1_ && y_ >= r_.y1)
      if (++i_ < i1_) r_ = m_.rect(list_[i_], width_, height_), y_ = r_.y0;
    if (i_ < i1_) fetch_(r_, y_++);
  }

 private:
  const TileMask& m_;
  const std::vector<size_t>& list_;
  size_t i_, i1_;
  int width_, height_;
  F fetch_;
  TileRect r_{0, 0, 0, 0};
  int y_ = 0;
};

// Each tile's fixed sample of pixels: in every row, every 15th column, shifted by
// 7 columns from row to row (so a row-wide edge is a few per cent of a tile's
// sample); all of a tile's pixels when that leaves fewer than 8.
struct TileSamples {
  std::vector<uint32_t> pixel;  // y * width + x, tile after tile
  std::vector<size_t> begin;    // tile k's samples are [begin[k], begin[k + 1])
  TileSamples(const TileMask& m, int width, int height) {
    for (size_t k = 0; k < m.tiles(); ++k) {
      begin.push_back(pixel.size());
      const TileRect r = m.rect(k, width, height);
      for (int y = r.y0; y < r.y1; ++y) {
        const int phase = (7 * y) % 15;
        for (int x = r.x0 + ((phase - r.x0 % 15) + 15) % 15; x < r.x1; x += 15)
          pixel.push_back(static_cast<uint32_t>(y * width + x));
      }
      if (pixel.size() - begin.back() >= 8) continue;
      pixel.resize(begin.back());
      for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) pixel.push_back(static_cast<uint32_t>(y * width + x));
    }
    begin.push_back(pixel.size());
  }
  size_t size() const { return pixel.size(); }
};

// The share of a tile's sample above its change: a stray pixel or two (a texture's
// sharpest point) do not set the tile's pace, an edge across it does.
constexpr double kTileQuantile = 0.985;
// A texture's motion is measured where its log intensity changes by this much per pixel or more.
constexpr float kTextureGradient = 0.05f;
// The most a tile's texture may move between its renders, pixels.
constexpr double kMaxMotionPx = 0.5;
// The share of the image's sample above the clock's step rule, as whole-frame steps use.
constexpr double kFrameQuantile = 0.995;

template <typename T>
void CopyTile(const cv::Mat& from, cv::Mat* to, const TileRect& r) {
  for (int y = r.y0; y < r.y1; ++y)
    CopySmall(from.ptr<T>(y) + r.x0, static_cast<size_t>(r.x1 - r.x0), to->ptr<T>(y) + r.x0);
}

// The tiles' pixels of `image`, one tile after the other, to put back with Restore.
template <typename T>
std::vector<T> Save(const cv::Mat& image, const std::vector<TileRect>& rects) {
  std::vector<T> saved;
  for (const TileRect& r : rects)
    for (int y = r.y0; y < r.y1; ++y) saved.insert(saved.end(), image.ptr<T>(y) + r.x0, image.ptr<T>(y) + r.x1);
  return saved;
}

template <typename T>
void Restore(const std::vector<T>& saved, const std::vector<TileRect>& rects, cv::Mat* image) {
  const T* from = saved.data();
  for (const TileRect& r : rects)
    for (int y = r.y0; y < r.y1; ++y, from += r.x1 - r.x0) std::copy(from, from + (r.x1 - r.x0), image->ptr<T>(y) + r.x0);
}

}  // namespace

Status EventSimulator::run_tiles(const TiledLuminanceFn& render, double t0_s, double t1_s, io::DecodeSink* sink,
                                 const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(o_.Check());
  if (o_.tile_px <= 0) {
    TileMask whole(width_, height_, std::max(width_, height_));
    whole.set_all(true);
    cv::Mat outline;
    return run([&](double t, cv::Mat* lum) { render(t, whole, lum, &outline); }, t0_s, t1_s, sink, progress);
  }
  TileMask mask(width_, height_, o_.tile_px);
  const size_t tiles = mask.tiles();
  const TileSamples samples(mask, width_, height_);
  const float eps = static_cast<float>(o_.log_eps);
  const double target = o_.adaptive_lambda * std::min(o_.threshold_pos, o_.threshold_neg);
  const double min_dt = o_.min_step_us * 1e-6, max_dt = o_.max_step_us * 1e-6;
  const double cap = std::max(o_.tile_max_step_us, o_.max_step_us) * 1e-6;
  const int64_t refractory = static_cast<int64_t>(std::llround(o_.refractory_us));
  const auto us = [](double t) { return static_cast<int64_t>(std::llround(t * 1e6)); };

  // prev_log: each pixel's log at its tile's last render (tile_t); next_log: at the
  // render being settled. outline and prev_outline: the outline pixels of both.
  cv::Mat lum, prev_log, next_log, outline, prev_outline;
  mask.set_all(true);
  render(t0_s, mask, &lum, &outline);
  ++renders_;
  tile_renders_ += tiles;
  to_log(lum, &prev_log);
  next_log = prev_log.clone();
  if (outline.empty()) outline = cv::Mat::zeros(height_, width_, CV_8UC1);
  prev_outline = outline.clone();
  if (reference_.empty()) reference_ = prev_log.clone();
  std::vector<double> tile_t(tiles, t0_s);
  std::vector<double> rate(tiles, std::numeric_limits<double>::infinity());  // each tile's change per second
  std::vector<float> change(tiles, 0), moved(tiles, 0);
  std::vector<double> patience(tiles, 0);  // the longest a tile may wait, from its motion
  std::vector<float> sample_change(samples.size(), 0);
  // The samples' change per second at their tile's last render.
  RankedFloats sample_rate(samples.size());
  std::vector<std::vector<Event>> tile_events(tiles);
  std::vector<Event> held;  // events not yet older than every tile's last render
  double step = 0;          // the clock's step being settled

  // The log of the listed tiles' pixels, from lum into next_log.
  const auto tiles_log = [&](const std::vector<size_t>& list) {
    ParallelForChunks(list.size(), 4, [&](size_t i0, size_t i1) {
      RowsAhead ahead(mask, list, i0, i1, width_, height_, [&](const TileRect& r, int y) {
        PrefetchPixels(lum.ptr<float>(y), r.x0, r.x1);
        PrefetchPixels(next_log.ptr<float>(y), r.x0, r.x1, true);
      });
      for (size_t i = i0; i < i1; ++i) {
        const TileRect r = mask.rect(list[i], width_, height_);
        for (int y = r.y0; y < r.y1; ++y) {
          ahead.step();
          LogSpan(lum.ptr<float>(y) + r.x0, next_log.ptr<float>(y) + r.x0, r.x1 - r.x0, eps);
        }
      }
    });
  };
  // A tile's change since its last render: each sample's |change| to
  // sample_change, and the tile's quantile over the samples on no outline.
  // Also the tile's motion over the interval, in pixels: a high quantile of the
  // samples' normal flow |change| / |gradient| where the texture has a gradient.
  const auto measure = [&](size_t k, std::vector<float>* buf, std::vector<float>* flow) {
    buf->clear();
    flow->clear();
    const float* a = prev_log.ptr<float>(0);
    const float* b = next_log.ptr<float>(0);
    const uint8_t* oa = prev_outline.ptr<uint8_t>(0);
    const uint8_t* ob = outline.ptr<uint8_t>(0);
    const uint32_t w = static_cast<uint32_t>(width_);
    for (size_t s = samples.begin[k]; s < samples.begin[k + 1]; ++s) {
      const uint32_t p = samples.pixel[s];
      sample_change[s] = std::abs(b[p] - a[p]);
      if (oa[p] | ob[p]) continue;
      buf->push_back(sample_change[s]);
      const uint32_t x = p % w, y = p / w;
      const float gx = 0.5f * (b[x + 1 < w ? p + 1 : p] - b[x > 0 ? p - 1 : p]);
      const float gy = 0.5f * (b[y + 1 < static_cast<uint32_t>(height_) ? p + w : p] - b[y > 0 ? p - w : p]);
      const float g = std::sqrt(gx * gx + gy * gy);
      if (g > kTextureGradient) flow->push_back(sample_change[s] / g);
    }
    moved[k] = 0;
    if (flow->size() >= 4) {
      const auto f = flow->begin() + static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(flow->size() - 1));
      std::nth_element(flow->begin(), f, flow->end());
      moved[k] = *f;
    }
    if (buf->empty()) return 0.0f;
    const auto q = buf->begin() + static_cast<std::ptrdiff_t>(kTileQuantile * static_cast<double>(buf->size() - 1));
    std::nth_element(buf->begin(), q, buf->end());
    return *q;
  };
  // The time each listed tile is being settled to (its log at that time is in next_log).
  std::vector<double> end_t(tiles, t0_s);
  const auto measure_all = [&](const std::vector<size_t>& list) {
    ParallelForChunks(list.size(), 4, [&](size_t i0, size_t i1) {
      std::vector<float> buf, flow;
      // The next tile's rows while a tile is measured: its samples and their neighbours lie in
      // them.
      const auto fetch_tile = [&](size_t k) {
        const TileRect r = mask.rect(k, width_, height_);
        for (int y = std::max(0, r.y0 - 1); y < std::min(height_, r.y1 + 1); ++y) {
          PrefetchPixels(prev_log.ptr<float>(y), r.x0, r.x1);
          PrefetchPixels(next_log.ptr<float>(y), r.x0, r.x1);
          PrefetchPixels(prev_outline.ptr<uint8_t>(y), r.x0, r.x1);
          PrefetchPixels(outline.ptr<uint8_t>(y), r.x0, r.x1);
        }
      };
      if (i0 < i1) fetch_tile(list[i0]);
      for (size_t i = i0; i < i1; ++i) {
        if (i + 1 < i1) fetch_tile(list[i + 1]);
        change[list[i]] = measure(list[i], &buf, &flow);
      }
    });
  };
  // The listed tiles' events over [tile_t, end_t], which then become their last render.
  const auto emit = [&](const std::vector<size_t>& list) {
    ParallelForChunks(list.size(), 2, [&](size_t i0, size_t i1) {
      std::vector<uint8_t> crossing(static_cast<size_t>(width_));
      RowsAhead ahead(mask, list, i0, i1, width_, height_, [&](const TileRect& r, int y) {
        PrefetchPixels(prev_log.ptr<float>(y), r.x0, r.x1, true);
        PrefetchPixels(next_log.ptr<float>(y), r.x0, r.x1);
        PrefetchPixels(reference_.ptr<float>(y), r.x0, r.x1, true);
        PrefetchPixels(c_pos_.ptr<float>(y), r.x0, r.x1);
        PrefetchPixels(c_neg_.ptr<float>(y), r.x0, r.x1);
        PrefetchPixels(&last_event_us_[static_cast<size_t>(y) * width_], r.x0, r.x1, true);
        PrefetchPixels(prev_outline.ptr<uint8_t>(y), r.x0, r.x1, true);
        PrefetchPixels(outline.ptr<uint8_t>(y), r.x0, r.x1);
      });
      for (size_t i = i0; i < i1; ++i) {
        const size_t k = list[i];
        const TileRect r = mask.rect(k, width_, height_);
        std::vector<Event>& out = tile_events[k];
        out.clear();
        for (int y = r.y0; y < r.y1; ++y) {
          ahead.step();
          const StepSpan span{prev_log.ptr<float>(y), next_log.ptr<float>(y), reference_.ptr<float>(y),
                              c_pos_.ptr<float>(y),   c_neg_.ptr<float>(y),   &last_event_us_[static_cast<size_t>(y) * width_],
                              y, r.x0, r.x1, us(tile_t[k]), us(end_t[k]), refractory};
          SpanEvents(span, crossing.data(), &out);
        }
        CopyTile<float>(next_log, &prev_log, r);
        CopyTile<uint8_t>(outline, &prev_outline, r);
      }
    });
    for (size_t k : list) {
      held.insert(held.end(), tile_events[k].begin(), tile_events[k].end());
      const double len = end_t[k] - tile_t[k];
      if (len > 0) {
        rate[k] = change[k] / len;
        // A texture moving more than a fraction of a pixel between renders may rise
        // and fall again unseen: the tile's wait keeps its motion below that.
        patience[k] = moved[k] > 0 ? std::min(cap, len * kMaxMotionPx / moved[k]) : cap;
        for (size_t s = samples.begin[k]; s < samples.begin[k + 1]; ++s)
          sample_rate.set(s, static_cast<float>(sample_change[s] / len));
      }
      tile_t[k] = end_t[k];
    }
  };
  // Settles the listed tiles, whose log at time b is in next_log: a tile's events
  // over its interval, unless its change is over twice the target and it is a
  // surprise (it had waited longer than a step, or a burst of change hit many
  // tiles at once, as a flash does, or it is being split already). A surprise is
  // rendered at its interval's middle and each half settled in turn, the tiles
  // that last met at one time together.
  std::function<void(const std::vector<size_t>&, double, bool)> settle = [&](const std::vector<size_t>& list, double b,
                                                                             bool splitting) {
    for (size_t k : list) end_t[k] = b;
    measure_all(list);
    bool burst = false;
    if (!splitting) {
      // More than whole-frame steps let through: a share of the image's samples past twice the target.
      size_t past = 0;
      for (size_t k : list)
        for (size_t s = samples.begin[k]; s < samples.begin[k + 1]; ++s) past += sample_change[s] > 2 * target;
      burst = static_cast<double>(past) > (1 - kFrameQuantile) * static_cast<double>(samples.size());
    }
    std::vector<size_t> done;
    std::map<double, std::vector<size_t>> split;  // by the start of their interval
    for (size_t k : list) {
      const double len = b - tile_t[k];
      const bool surprise = splitting || burst || len > 1.5 * step;
      if (change[k] > 2 * target && len > 1.5 * min_dt && surprise)
        split[tile_t[k]].push_back(k);
      else
        done.push_back(k);
    }
    emit(done);
    for (auto& [a, group] : split) {
      // The group's log and outlines at b, kept while its first half is settled.
      std::vector<TileRect> rects;
      for (size_t k : group) rects.push_back(mask.rect(k, width_, height_));
      const std::vector<float> log_b = Save<float>(next_log, rects);
      const std::vector<uint8_t> outline_b = Save<uint8_t>(outline, rects);
      TileMask part(width_, height_, o_.tile_px);
      for (size_t k : group) part.due[k] = 1;
      const double m = 0.5 * (a + b);
      render(m, part, &lum, &outline);
      ++renders_;
      tile_renders_ += group.size();
      tiles_log(group);
      settle(group, m, true);
      Restore(log_b, rects, &next_log);
      Restore(outline_b, rects, &outline);
      settle(group, b, true);
    }
  };

  std::vector<Event> writing;
  std::future<Status> pending;  // writes `writing` (declared after it: destroyed first, waiting)
  const auto wait_pending = [&]() -> Status { return pending.valid() ? pending.get() : Status::Ok(); };
  std::vector<size_t> due;
  double t = t0_s;
  double dt = std::min(o_.max_step_us, 1000.0) * 1e-6;
  while (t < t1_s) {
    const double t_next = std::min(t + dt, t1_s);
    const bool last = t_next >= t1_s;
    step = t_next - t;
    // Due: the tiles that would pass the target or the cap by the next step.
    due.clear();
    for (size_t k = 0; k < tiles; ++k) {
      const double wait = t_next - tile_t[k] + dt;
      mask.due[k] = static_cast<uint8_t>(last || wait > patience[k] || rate[k] * wait > target);
      if (mask.due[k]) due.push_back(k);
    }
    if (!due.empty()) {
      render(t_next, mask, &lum, &outline);
      ++renders_;
      tile_renders_ += due.size();
      tiles_log(due);
      settle(due, t_next, false);
    }
    add_noise(us(t), us(t_next), &held);
    // Events before every tile's last render are final.
    int64_t horizon = last ? std::numeric_limits<int64_t>::max() : us(t_next);
    for (size_t k = 0; k < tiles && !last; ++k) horizon = std::min(horizon, us(tile_t[k]));
    const auto final_end =
        std::partition(held.begin(), held.end(), [horizon](const Event& e) { return e.t_us < horizon; });
    SACCADE_RETURN_IF_ERROR(wait_pending());
    writing.assign(held.begin(), final_end);
    held.erase(held.begin(), final_end);
    events_ += writing.size();
    pending = std::async(std::launch::async, [&writing, sink]() -> Status {
      SortEvents(&writing);
      return writing.empty() ? Status::Ok() : sink->on_events(writing.data(), writing.size());
    });
    t = t_next;
    // The clock's step follows the whole-frame rule over every tile's last rates:
    // the image's high quantile of change (at least 2 % of its largest) near the target.
    const auto [quantile, largest] = sample_rate.kth_and_max(
        static_cast<size_t>(kFrameQuantile * static_cast<double>(sample_rate.size() - 1)));
    const double high = std::max<double>(quantile, 0.02 * largest);
    dt = high > 1e-9 ? std::clamp(target / high, min_dt, max_dt) : max_dt;
    if (!progress.report((t - t0_s) / (t1_s - t0_s), "simulating events")) {
      (void)wait_pending();
      return Status::Cancelled();
    }
  }
  return wait_pending();
}

}  // namespace saccade::sim
