#include "engine/sim/event_simulator.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <future>
#include <limits>
#include <utility>

#include "engine/core/parallel.h"
#include "engine/sim/event_pixels.h"

namespace saccade::sim {

const OptionFields<EventSimOptions>& EventSimOptions::Fields() {
  static const auto f =
      OptionFields<EventSimOptions>()
          .add("threshold_pos", &EventSimOptions::threshold_pos, "log", "ON contrast threshold", 0.01, 5)
          .add("threshold_neg", &EventSimOptions::threshold_neg, "log", "OFF contrast threshold", 0.01, 5)
          .add("threshold_sigma", &EventSimOptions::threshold_sigma, "log", "threshold mismatch (std)", 0, 1)
          .add("refractory_us", &EventSimOptions::refractory_us, "us", "refractory period", 0, 1e6)
          .add("noise_rate_hz", &EventSimOptions::noise_rate_hz, "Hz", "background activity per pixel", 0, 1e4)
          .add("hot_pixels", &EventSimOptions::hot_pixels, "pixels", "number of hot pixels", 0, 1e6)
          .add("hot_rate_hz", &EventSimOptions::hot_rate_hz, "Hz", "rate of each hot pixel", 0, 1e6)
          .add("log_eps", &EventSimOptions::log_eps, "", "offset inside the log", 1e-6, 1)
          .add("adaptive_lambda", &EventSimOptions::adaptive_lambda, "", "target change per step / threshold", 0.05, 10)
          .add("min_step_us", &EventSimOptions::min_step_us, "us", "smallest render step", 1, 1e6)
          .add("max_step_us", &EventSimOptions::max_step_us, "us", "largest render step", 1, 1e7)
          .add("tile_px", &EventSimOptions::tile_px, "pixels", "tile side for per-tile render steps (0: whole frame)", 0, 4096)
          .add("tile_max_step_us", &EventSimOptions::tile_max_step_us, "us", "longest a tile goes without a render", 1, 1e7);
  return f;
}

EventSimulator::EventSimulator(const EventSimOptions& o, int w, int h, unsigned seed)
    : o_(o), width_(w), height_(h), rng_(seed) {
  c_pos_.create(h, w, CV_32F);
  c_neg_.create(h, w, CV_32F);
  std::normal_distribution<double> n(0, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      c_pos_.at<float>(y, x) = static_cast<float>(std::max(0.01, o.threshold_pos + o.threshold_sigma * n(rng_)));
      c_neg_.at<float>(y, x) = static_cast<float>(std::max(0.01, o.threshold_neg + o.threshold_sigma * n(rng_)));
    }
  last_event_us_.assign(static_cast<size_t>(w) * h, INT64_MIN / 2);
  std::uniform_int_distribution<int> pix(0, w * h - 1);
  for (int i = 0; i < o.hot_pixels; ++i) hot_.push_back(pix(rng_));
}

void EventSimulator::to_log(const cv::Mat& lum, cv::Mat* out, const cv::Mat* prev, float* row_max) const {
  out->create(lum.rows, lum.cols, CV_32F);
  const float eps = static_cast<float>(o_.log_eps);
  // Runs of rows taken in turn: a thread that loses its core to the RGB frames'
  // thread does not hold up the rest.
  ParallelForChunks(static_cast<size_t>(lum.rows), 16, [&](size_t r0, size_t r1) {
    for (size_t y = r0; y < r1; ++y) {
      const float* s = lum.ptr<float>(static_cast<int>(y));
      float* d = out->ptr<float>(static_cast<int>(y));
      LogSpan(s, d, lum.cols, eps);
      if (!prev) continue;
      const float* p = prev->ptr<float>(static_cast<int>(y));
      float mx = 0;
      int x = 0;
#if defined(__SSE2__)
      // Eight running maxima in two registers (one running maximum waits for the
      // last comparison at every pixel). maxps(v, m) is v > m ? v : m, so like
      // std::max(m, v) it passes over a NaN; the values are never -0, so the order of
      // the comparisons does not change the result.
      const __m128 sign = _mm_set1_ps(-0.0f);
      __m128 m0 = _mm_setzero_ps(), m1 = _mm_setzero_ps();
      for (; x + 8 <= lum.cols; x += 8) {
        m0 = _mm_max_ps(_mm_andnot_ps(sign, _mm_sub_ps(_mm_loadu_ps(d + x), _mm_loadu_ps(p + x))), m0);
        m1 = _mm_max_ps(_mm_andnot_ps(sign, _mm_sub_ps(_mm_loadu_ps(d + x + 4), _mm_loadu_ps(p + x + 4))), m1);
      }
      float m8[4];
      _mm_storeu_ps(m8, _mm_max_ps(m0, m1));
      for (float m : m8) mx = std::max(mx, m);
#endif
      for (; x < lum.cols; ++x) mx = std::max(mx, std::abs(d[x] - p[x]));
      row_max[y] = mx;
    }
  });
}

void EventSimulator::add_noise(int64_t t0, int64_t t1, std::vector<Event>* out) {
  const double dt_s = (t1 - t0) * 1e-6;
  std::uniform_int_distribution<int64_t> when(t0, std::max(t0, t1 - 1));
  std::bernoulli_distribution pol(0.5);
  if (o_.noise_rate_hz > 0) {
    std::poisson_distribution<long> count(o_.noise_rate_hz * dt_s * width_ * height_);
    std::uniform_int_distribution<int> px(0, width_ - 1), py(0, height_ - 1);
    for (long k = count(rng_); k > 0; --k) {
      const int x = px(rng_), y = py(rng_);
      out->emplace_back(when(rng_), static_cast<uint16_t>(x), static_cast<uint16_t>(y), pol(rng_) ? 1 : 0);
    }
  }
  for (int p : hot_) {
    std::poisson_distribution<long> count(o_.hot_rate_hz * dt_s);
    for (long k = count(rng_); k > 0; --k)
      out->emplace_back(when(rng_), static_cast<uint16_t>(p % width_), static_cast<uint16_t>(p / width_), pol(rng_) ? 1 : 0);
  }
}

namespace {

// flags[x] = 1 where the log intensity l reaches the pixel's ON or OFF level around
// its reference, the test of the event loop below.
void CrossingPixels(const float* __restrict l, const float* __restrict ref, const float* __restrict c_pos,
                    const float* __restrict c_neg, int w, uint8_t* __restrict flags) {
  for (int x = 0; x < w; ++x)
    flags[x] = static_cast<uint8_t>((l[x] >= ref[x] + c_pos[x]) | (l[x] <= ref[x] - c_neg[x]));
}

// Sorts 64-bit keys by their bytes, least significant first (a pass per byte, stable, so
// each pass keeps the order of the ones before); a byte every key shares needs no pass.
// In forward-collision's profile a step's few thousand keys took 0.3 % of the run, against
// std::sort's 1.4-2.2 %.
void RadixSort(std::vector<uint64_t>* keys) {
  const size_t n = keys->size();
  if (n < 64) {
    std::sort(keys->begin(), keys->end());
    return;
  }
  uint32_t count[8][256] = {};
  for (const uint64_t k : *keys)
    for (int d = 0; d < 8; ++d) ++count[d][(k >> (8 * d)) & 255];
  std::vector<uint64_t> other(n);
  uint64_t* from = keys->data();
  uint64_t* to = other.data();
  for (int d = 0; d < 8; ++d) {
    uint32_t* c = count[d];
    if (c[(from[0] >> (8 * d)) & 255] == n) continue;
    uint32_t sum = 0;
    for (int v = 0; v < 256; ++v) sum += std::exchange(c[v], sum);
    for (size_t i = 0; i < n; ++i) to[c[(from[i] >> (8 * d)) & 255]++] = from[i];
    std::swap(from, to);
  }
  if (from != keys->data()) std::copy(from, from + n, keys->data());
}

}  // namespace

void SortEvents(std::vector<Event>* events) {
  // A total order, so the output does not depend on how rows were split. The
  // events of a step fit one 64-bit key each (time from the step's first, row,
  // column, polarity, in that order of significance), and an event is its key:
  // sorting the keys is sorting the events, without a comparison per field.
  std::vector<Event>& ev = *events;
  if (ev.size() < 2) return;
  int64_t t0 = ev[0].t_us, t1 = ev[0].t_us;
  bool packable = true;
  for (const Event& e : ev) {
    t0 = std::min(t0, e.t_us);
    t1 = std::max(t1, e.t_us);
    packable &= e.x < 8192 && e.y < 8192 && (e.polarity == 0 || e.polarity == 1);
  }
  constexpr int kPixelBits = 13 + 13 + 1;
  if (!packable || static_cast<uint64_t>(t1 - t0) >> (64 - kPixelBits) != 0) {
    std::sort(ev.begin(), ev.end(), [](const Event& l, const Event& m) {
      if (l.t_us != m.t_us) return l.t_us < m.t_us;
      if (l.y != m.y) return l.y < m.y;
      if (l.x != m.x) return l.x < m.x;
      return l.polarity < m.polarity;
    });
    return;
  }
  std::vector<uint64_t> keys(ev.size());
  for (size_t i = 0; i < ev.size(); ++i)
    keys[i] = static_cast<uint64_t>(ev[i].t_us - t0) << kPixelBits | uint64_t{ev[i].y} << 14 | uint64_t{ev[i].x} << 1 |
              static_cast<uint64_t>(ev[i].polarity);
  RadixSort(&keys);
  for (size_t i = 0; i < ev.size(); ++i) {
    const uint64_t k = keys[i];
    ev[i] = Event(t0 + static_cast<int64_t>(k >> kPixelBits), static_cast<uint16_t>(k >> 1 & 0x1FFF),
                  static_cast<uint16_t>(k >> 14 & 0x1FFF), static_cast<int8_t>(k & 1));
  }
}

void LogSpan(const float* s, float* d, int n, float eps) {
  // Runs of one value (the sky) take one log.
  float arg = std::numeric_limits<float>::quiet_NaN(), log_arg = 0;
  for (int x = 0; x < n; ++x) {
    const float a = eps + std::max(0.0f, s[x]);
    if (a != arg) arg = a, log_arg = std::log(a);
    d[x] = log_arg;
  }
}

void SpanEvents(const StepSpan& s, uint8_t* crossing, std::vector<Event>* out) {
  const float* a = s.a;
  const float* b = s.b;
  float* ref = s.ref;
  const float* cp = s.c_pos;
  const float* cn = s.c_neg;
  int64_t* last = s.last_us;
  // The pixels that cross a threshold, found by a loop the compiler vectorises.
  CrossingPixels(b + s.x0, ref + s.x0, cp + s.x0, cn + s.x0, s.x1 - s.x0, crossing + s.x0);
  for (int x = s.x0; x < s.x1; ++x) {
    if (x + 8 <= s.x1 && (x & 7) == 0) {  // most pixels cross nothing: eight flags at a time
      uint64_t eight;
      std::memcpy(&eight, &crossing[static_cast<size_t>(x)], sizeof eight);
      if (!eight) {
        x += 7;
        continue;
      }
    }
    if (!crossing[static_cast<size_t>(x)]) continue;
    const float l0 = a[x], l1 = b[x];
    float r = ref[x];
    const float dl = l1 - l0;
    while (true) {
      float level;
      int8_t p;
      if (l1 >= r + cp[x]) {
        level = r + cp[x];
        p = 1;
      } else if (l1 <= r - cn[x]) {
        level = r - cn[x];
        p = 0;
      } else {
        break;
      }
      // Linear interpolation of the crossing time inside the step.
      double frac = std::abs(dl) > 1e-12 ? (level - l0) / dl : 1.0;
      frac = std::clamp(frac, 0.0, 1.0);
      const int64_t te = s.t_us0 + static_cast<int64_t>(std::floor(frac * (s.t_us1 - s.t_us0)));
      r = level;
      if (te - last[x] >= s.refractory_us) {
        out->emplace_back(te, static_cast<uint16_t>(x), static_cast<uint16_t>(s.y), p);
        last[x] = te;
      }
    }
    ref[x] = r;
  }
}

Status EventSimulator::run(const LuminanceFn& render, double t0_s, double t1_s, io::DecodeSink* sink,
                           const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(o_.Check());
  if (o_.tile_px > 0)
    return run_tiles([&render](double t, const TileMask&, cv::Mat* lum, cv::Mat*) { render(t, lum); }, t0_s, t1_s,
                     sink, progress);
  cv::Mat lum, prev_log, next_log;
  render(t0_s, &lum);
  ++renders_;
  to_log(lum, &prev_log);
  if (reference_.empty()) reference_ = prev_log.clone();

  // Per-row outputs: each worker writes only to the rows it owns.
  std::vector<std::vector<Event>> row_events(static_cast<size_t>(height_));
  std::vector<float> row_max(static_cast<size_t>(height_));
  std::vector<float> sample;
  std::vector<Event> step_events;
  // The last step's events, sorted and written by `pending` while this step renders
  // (declared after them, `pending` is destroyed first, waiting for the task).
  std::vector<Event> writing;
  std::future<Status> pending;
  const auto wait_pending = [&]() -> Status { return pending.valid() ? pending.get() : Status::Ok(); };
  double t = t0_s;
  double dt = std::min(o_.max_step_us, 1000.0) * 1e-6;
  const double min_dt = o_.min_step_us * 1e-6, max_dt = o_.max_step_us * 1e-6;
  const double c_min = std::min(o_.threshold_pos, o_.threshold_neg);
  const int64_t refractory = static_cast<int64_t>(std::llround(o_.refractory_us));

  while (t < t1_s) {
    const double t_next = std::min(t + dt, t1_s);
    render(t_next, &lum);
    ++renders_;
    // The log image, and the largest change over the step, to check the step and to choose the next.
    to_log(lum, &next_log, &prev_log, row_max.data());
    const float max_change = *std::max_element(row_max.begin(), row_max.end());
    // Object silhouettes are hard edges: a pixel they cross jumps whatever the
    // step, so steps are chosen from a high percentile of the change, not its max.
    sample.clear();
    for (int y = 0; y < height_; y += 3) {
      const float* a = prev_log.ptr<float>(y);
      const float* b = next_log.ptr<float>(y);
      for (int x = (y / 3) % 5; x < width_; x += 5) sample.push_back(std::abs(b[x] - a[x]));
    }
    const size_t q = static_cast<size_t>(0.995 * (sample.size() - 1));
    std::nth_element(sample.begin(), sample.begin() + q, sample.end());
    const float high_change = std::max(sample[q], max_change * 0.02f);
    const double step = t_next - t;
    if (high_change > 2 * o_.adaptive_lambda * c_min && step > min_dt * 1.5) {
      dt = std::max(min_dt, step / 2);  // too coarse: redo with half the step
      continue;
    }

    // Events of every pixel for the step [t, t_next] (rows in runs taken in turn:
    // events concentrate on a few rows).
    const int64_t t_us0 = static_cast<int64_t>(std::llround(t * 1e6));
    const int64_t t_us1 = static_cast<int64_t>(std::llround(t_next * 1e6));
    ParallelForChunks(static_cast<size_t>(height_), 16, [&](size_t r0, size_t r1) {
      std::vector<uint8_t> crossing(static_cast<size_t>(width_));
      for (size_t y = r0; y < r1; ++y) {
        std::vector<Event>& out = row_events[y];
        out.clear();
        const int row = static_cast<int>(y);
        const StepSpan span{prev_log.ptr<float>(row), next_log.ptr<float>(row), reference_.ptr<float>(row),
                            c_pos_.ptr<float>(row),   c_neg_.ptr<float>(row),   &last_event_us_[y * static_cast<size_t>(width_)],
                            row, 0, width_, t_us0, t_us1, refractory};
        SpanEvents(span, crossing.data(), &out);
      }
    });
    step_events.clear();
    for (const auto& v : row_events) step_events.insert(step_events.end(), v.begin(), v.end());
    add_noise(t_us0, t_us1, &step_events);
    events_ += step_events.size();
    SACCADE_RETURN_IF_ERROR(wait_pending());
    std::swap(writing, step_events);
    pending = std::async(std::launch::async, [&writing, sink]() -> Status {
      SortEvents(&writing);
      return writing.empty() ? Status::Ok() : sink->on_events(writing.data(), writing.size());
    });

    std::swap(prev_log, next_log);
    t = t_next;
    // ESIM: the next step brings the largest change near lambda x threshold.
    const double rate = high_change / step;
    dt = rate > 1e-9 ? std::clamp(o_.adaptive_lambda * c_min / rate, min_dt, max_dt) : max_dt;
    if (!progress.report((t - t0_s) / (t1_s - t0_s), "simulating events")) {
      (void)wait_pending();
      return Status::Cancelled();
    }
  }
  return wait_pending();
}

}  // namespace saccade::sim
