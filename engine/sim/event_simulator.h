// The event camera simulator, in the manner of ESIM / v2e: per-pixel log
// intensity rendered at adaptively chosen times, events at every crossing of a
// per-pixel contrast threshold with the time interpolated linearly between two
// renders, polarity-specific thresholds with pixel-to-pixel mismatch, a
// refractory period, background-activity noise and hot pixels.
//
// Adaptive sampling (ESIM): after each step the largest per-pixel change of log
// intensity (its 99.5th percentile over the pixels: hard outlines jump whatever
// the step) sets the next step so that it stays near `adaptive_lambda` times the
// threshold; a step whose change exceeds twice that is redone with half the step. Fast motion near a collision is thus sampled finely and slow
// motion cheaply.
//
// Tiled steps (tile_px > 0): the same rule applied to each square tile of the
// image on its own, so that the sky or a distant facade is not rendered at the
// pace of the road under the car. Tiles share one clock, whose step follows the
// whole-frame rule over every tile's last rates; at each step a tile is rendered
// when, at its last rate, waiting one more step would take its change past
// lambda x threshold, its texture's motion past half a pixel (a texture that moves
// further may rise and fall again between two renders) or its wait past
// tile_max_step_us. A tile's change is a high
// quantile of a fixed sample of its pixels, leaving out pixels on an object's
// outline (their step does not shrink with the time step). A tile whose change
// comes out over twice the target after it waited (an object moving into it), or
// when much of the image does so at once (a flash), is rendered again in its own
// past, halving its interval down to min_step_us, so that a sudden change is timed
// as finely as with whole-frame steps. The tiles' events are held until every tile
// has been rendered past them, then written in time order.
#pragma once

#include <functional>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/options.h"
#include "engine/core/progress.h"
#include "engine/io/decode_sink.h"
#include "engine/sim/tile_mask.h"

namespace saccade::sim {

struct EventSimOptions {
  double threshold_pos = 0.15;     // ON contrast threshold, log intensity
  double threshold_neg = 0.15;     // OFF contrast threshold, log intensity
  double threshold_sigma = 0.03;   // pixel-to-pixel standard deviation of the thresholds
  double refractory_us = 10;       // a pixel stays silent this long after an event, us
  double noise_rate_hz = 0.1;      // background activity per pixel, events/s
  int hot_pixels = 0;              // number of hot pixels
  double hot_rate_hz = 200;        // event rate of each hot pixel, events/s
  double log_eps = 0.02;           // log(eps + intensity): keeps dark pixels from exploding
  double adaptive_lambda = 1.0;    // target largest log change per step, fraction of the threshold
  double min_step_us = 20;         // smallest render step, us
  double max_step_us = 5000;       // largest render step, us
  int tile_px = 0;                 // side of tiles rendered at their own times; 0: the whole frame at once
  double tile_max_step_us = 50000; // longest a tile goes without a render, us

  static const OptionFields<EventSimOptions>& Fields();
  Status Check() const { return Fields().CheckRanges(*this); }
};

// Renders the luminance (linear, [0, 1]) of every pixel at time t_s into a CV_32FC1 image.
using LuminanceFn = std::function<void(double t_s, cv::Mat* luminance)>;
// Renders the pixels of the due tiles of `due` at t_s; the others are not read.
// The same images are passed at every call. `outline` (CV_8UC1) may be set to 1
// where a pixel lies on an object's outline, whose step does not shrink with the
// time step; left empty, no pixel is taken as one.
using TiledLuminanceFn = std::function<void(double t_s, const TileMask& due, cv::Mat* luminance, cv::Mat* outline)>;

class EventSimulator {
 public:
  EventSimulator(const EventSimOptions& options, int width, int height, unsigned seed);

  // Simulates [t0_s, t1_s) and writes the events, time-sorted, to `sink`. A step's
  // events are sorted and passed to the sink on a second thread while the next step
  // renders; the sink's calls never overlap and all have returned when run does.
  // With tile_px > 0, every render is of the whole frame and tiles read their own pixels.
  Status run(const LuminanceFn& render, double t0_s, double t1_s, io::DecodeSink* sink, const Progress& progress);
  // The same, with renders of only the tiles due; with tile_px = 0, of the whole frame.
  Status run_tiles(const TiledLuminanceFn& render, double t0_s, double t1_s, io::DecodeSink* sink,
                   const Progress& progress);

  uint64_t events() const { return events_; }
  uint64_t renders() const { return renders_; }
  // Tiles rendered, summed over the renders (0 with whole-frame steps).
  uint64_t tile_renders() const { return tile_renders_; }
  // The per-pixel thresholds drawn from the seed (for tests).
  const cv::Mat& thresholds_pos() const { return c_pos_; }
  const cv::Mat& thresholds_neg() const { return c_neg_; }

 private:
  // log(eps + max(0, lum)) per pixel; with `prev`, also each row's largest |change| from it.
  void to_log(const cv::Mat& lum, cv::Mat* log_i, const cv::Mat* prev = nullptr, float* row_max = nullptr) const;
  void add_noise(int64_t t0_us, int64_t t1_us, std::vector<Event>* out);

  EventSimOptions o_;
  int width_, height_;
  std::mt19937_64 rng_;
  cv::Mat c_pos_, c_neg_;     // CV_32F per-pixel thresholds
  cv::Mat reference_;         // CV_32F log intensity at each pixel's last event
  std::vector<int64_t> last_event_us_;
  std::vector<int> hot_;      // pixel indices of hot pixels
  uint64_t events_ = 0, renders_ = 0, tile_renders_ = 0;
};

}  // namespace saccade::sim
