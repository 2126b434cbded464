// The event simulator against exact answers: brightness ramps, motion, noise.
#include "engine/sim/event_simulator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/decode_sink.h"

namespace saccade::sim {
namespace {

EventSimOptions Quiet() {
  EventSimOptions o;
  o.noise_rate_hz = 0;
  o.refractory_us = 0;
  return o;
}

// Uniform brightness that changes with time: luminance(t) for every pixel.
LuminanceFn Uniform(std::function<double(double)> lum, int w, int h) {
  return [=](double t, cv::Mat* m) { *m = cv::Mat(h, w, CV_32F, cv::Scalar(lum(t))); };
}

TEST(EventSimulatorTest, BrighteningGivesOnlyOnEventsOneThresholdApart) {
  const int w = 40, h = 30;
  EventSimOptions o = Quiet();
  EventSimulator sim(o, w, h, 7);
  io::MemorySink sink;
  // log(eps + I) rises linearly from log(0.12) to log(1.02) over 10 ms.
  const double l0 = std::log(0.12), l1 = std::log(1.02);
  const auto lum = [&](double t) { return std::exp(l0 + (l1 - l0) * std::min(1.0, t / 0.01)) - 0.02; };
  ASSERT_TRUE(sim.run(Uniform(lum, w, h), 0.0, 0.01, &sink, Progress()).ok());
  std::vector<int> per_pixel(w * h, 0);
  for (const Event& e : sink.events.span()) {
    ASSERT_EQ(e.polarity, 1);
    ++per_pixel[e.y * w + e.x];
  }
  // Exactly floor(total change / that pixel's threshold) events, at the crossing times.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double c = sim.thresholds_pos().at<float>(y, x);
      EXPECT_EQ(per_pixel[y * w + x], static_cast<int>(std::floor((l1 - l0) / c + 1e-5))) << x << "," << y;
    }
  // The k-th event of a pixel falls where the log intensity crossed k thresholds.
  const double c00 = sim.thresholds_pos().at<float>(0, 0);
  int k = 0;
  for (const Event& e : sink.events.span()) {
    if (e.x != 0 || e.y != 0) continue;
    ++k;
    const double t_cross = 0.01 * k * c00 / (l1 - l0);
    EXPECT_NEAR(e.t_us * 1e-6, t_cross, 2e-6 + 1e-6);
  }
}

TEST(EventSimulatorTest, DarkeningGivesOffEventsAndThresholdsFollowTheOptions) {
  const int w = 20, h = 10;
  EventSimOptions o = Quiet();
  o.threshold_neg = 0.3;
  o.threshold_sigma = 0;
  EventSimulator sim(o, w, h, 8);
  io::MemorySink sink;
  const auto lum = [](double t) { return std::exp(std::log(1.02) - 1.0 * std::min(1.0, t / 0.005)) - 0.02; };
  ASSERT_TRUE(sim.run(Uniform(lum, w, h), 0.0, 0.005, &sink, Progress()).ok());
  // A log drop of 1.0 with a 0.3 threshold: 3 OFF events per pixel.
  EXPECT_EQ(sink.events.size(), static_cast<size_t>(3 * w * h));
  for (const Event& e : sink.events.span()) EXPECT_EQ(e.polarity, 0);
}

TEST(EventSimulatorTest, RefractoryPeriodDropsEventsTooSoonAfterTheLast) {
  const int w = 8, h = 8;
  EventSimOptions o = Quiet();
  o.threshold_sigma = 0;
  o.refractory_us = 1000;
  EventSimulator sim(o, w, h, 9);
  io::MemorySink sink;
  // 2.0 log units in 2 ms: 13 crossings 150 us apart; at most one per ms passes.
  const auto lum = [](double t) { return std::exp(std::log(0.12) + 2.0 * std::min(1.0, t / 0.002)) - 0.02; };
  ASSERT_TRUE(sim.run(Uniform(lum, w, h), 0.0, 0.002, &sink, Progress()).ok());
  std::vector<int64_t> last(w * h, INT64_MIN / 2);
  for (const Event& e : sink.events.span()) {
    EXPECT_GE(e.t_us - last[e.y * w + e.x], 1000);
    last[e.y * w + e.x] = e.t_us;
  }
  EXPECT_LE(sink.events.size(), static_cast<size_t>(2 * w * h));
  EXPECT_GE(sink.events.size(), static_cast<size_t>(w * h));
}

// A vertical sine grating of log contrast `amplitude` moving right at `speed` px/s.
LuminanceFn Grating(double amplitude, double speed, int w, int h) {
  return [=](double t, cv::Mat* m) {
    m->create(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m->at<float>(y, x) = static_cast<float>(0.3 * std::exp(amplitude * std::sin(2 * M_PI * (x - speed * t) / 16.0)));
  };
}

uint64_t CountEvents(double amplitude, double speed) {
  EventSimOptions o = Quiet();
  EventSimulator sim(o, 64, 16, 11);
  io::MemorySink sink;
  EXPECT_TRUE(sim.run(Grating(amplitude, speed, 64, 16), 0.0, 0.2, &sink, Progress()).ok());
  return sink.events.size();
}

TEST(EventSimulatorTest, EventCountScalesWithSpeedAndContrast) {
  const double base = static_cast<double>(CountEvents(0.6, 40));
  ASSERT_GT(base, 1000);
  EXPECT_NEAR(CountEvents(0.6, 80) / base, 2.0, 0.15);   // twice the speed, twice the crossings
  EXPECT_NEAR(CountEvents(1.2, 40) / base, 2.0, 0.25);   // twice the log contrast, twice the crossings
}

TEST(EventSimulatorTest, PolarityFollowsTheSignOfTheChange) {
  // Over a short run each pixel's log intensity changes monotonically.
  const int w = 64, h = 8;
  EventSimOptions o = Quiet();
  o.threshold_pos = o.threshold_neg = 0.05;
  EventSimulator sim(o, w, h, 12);
  io::MemorySink sink;
  const LuminanceFn g = Grating(0.8, 20, w, h);
  ASSERT_TRUE(sim.run(g, 0.0, 0.05, &sink, Progress()).ok());
  cv::Mat a, b;
  g(0.0, &a);
  g(0.05, &b);
  ASSERT_GT(sink.events.size(), 100u);
  for (const Event& e : sink.events.span()) {
    const double d = std::log(0.02 + b.at<float>(e.y, e.x)) - std::log(0.02 + a.at<float>(e.y, e.x));
    EXPECT_EQ(e.polarity, d > 0 ? 1 : 0) << e.x;
  }
}

TEST(EventSimulatorTest, BackgroundNoiseHasTheSetRate) {
  EventSimOptions o;
  o.noise_rate_hz = 5;
  EventSimulator sim(o, 100, 100, 13);
  io::MemorySink sink;
  ASSERT_TRUE(sim.run(Uniform([](double) { return 0.5; }, 100, 100), 0.0, 1.0, &sink, Progress()).ok());
  EXPECT_NEAR(static_cast<double>(sink.events.size()), 5.0 * 100 * 100, 5.0 * 100 * 100 * 0.05);
  int64_t prev = INT64_MIN;
  for (const Event& e : sink.events.span()) {
    ASSERT_GE(e.t_us, prev);
    prev = e.t_us;
  }
}

TEST(EventSimulatorTest, SameSeedSameEvents) {
  const auto run = [](unsigned seed) {
    EventSimOptions o;
    o.noise_rate_hz = 2;
    EventSimulator sim(o, 64, 16, seed);
    io::MemorySink sink;
    EXPECT_TRUE(sim.run(Grating(0.6, 40, 64, 16), 0.0, 0.05, &sink, Progress()).ok());
    return std::vector<Event>(sink.events.span().begin(), sink.events.span().end());
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

// A sink that fails on its third batch and counts the calls it gets.
class FailingSink final : public io::DecodeSink {
 public:
  Status on_events(const Event*, size_t) override {
    ++calls;
    return calls == 3 ? Status::IoError("disk full") : Status::Ok();
  }
  int calls = 0;
};

TEST(EventSimulatorTest, ASinkFailureStopsTheRunWithItsError) {
  // The steps are written on a second thread: the failure of the third comes back
  // from run, which calls the sink no more after it.
  EventSimOptions o = Quiet();
  EventSimulator sim(o, 64, 16, 3);
  FailingSink sink;
  const Status st = sim.run(Grating(0.6, 40, 64, 16), 0.0, 0.2, &sink, Progress());
  EXPECT_EQ(st.code(), StatusCode::kIoError);
  EXPECT_NE(st.message().find("disk full"), std::string::npos);
  EXPECT_EQ(sink.calls, 3);
}

TEST(EventSimulatorTest, CancellingWaitsForTheLastWrite) {
  EventSimOptions o = Quiet();
  EventSimulator sim(o, 64, 16, 3);
  io::MemorySink sink;
  int reports = 0;
  const Progress progress([&](double, const std::string&) { return ++reports < 5; });
  EXPECT_EQ(sim.run(Grating(0.6, 40, 64, 16), 0.0, 0.2, &sink, progress).code(), StatusCode::kCancelled);
  EXPECT_EQ(reports, 5);
  // Every step simulated before the cancel was written, and in time order.
  EXPECT_GT(sink.events.size(), 0u);
  EXPECT_EQ(sink.events.size(), sim.events());
  int64_t prev = INT64_MIN;
  for (const Event& e : sink.events.span()) {
    ASSERT_GE(e.t_us, prev);
    prev = e.t_us;
  }
}

}  // namespace
}  // namespace saccade::sim
