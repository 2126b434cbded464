// rgb-foe through the runner: frames of a textured plane looming at a known TTC,
// stamped on their own clock, and the estimates placed on the event clock.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "engine/io/frames.h"
#include "engine/ttc/ttc_runner.h"

namespace saccade::ttc {
namespace {

constexpr double kTtcAtZero = 2.0;  // s, on the frames' clock

// The image scale of a fronto-parallel plane closing at constant speed: 1 / Z(t).
double Scale(int64_t t_us) { return 1.0 / (1.0 - static_cast<double>(t_us) * 1e-6 / kTtcAtZero); }

// A blob texture zoomed about the image centre by Scale(t).
class LoomingFrames final : public io::FrameSource {
 public:
  LoomingFrames() {
    for (int64_t t = 0; t <= 500000; t += 50000) t_us_.push_back(t);
    width_ = 640, height_ = 480;
    kind_ = "memory";
    texture_ = cv::Mat(height_, width_, CV_8U);
    cv::RNG rng(7);
    rng.fill(texture_, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(texture_, texture_, cv::Size(0, 0), 2.0);
    cv::normalize(texture_, texture_, 0, 255, cv::NORM_MINMAX);
  }
  Result<cv::Mat> read(size_t k) override {
    const double s = Scale(t_us_[k]);
    const cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(319.5f, 239.5f), 0.0, s);
    cv::Mat out;
    cv::warpAffine(texture_, out, m, texture_.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
    return out;
  }

 private:
  cv::Mat texture_;
};

TEST(RgbTtcRunner, EstimatesGoOnTheEventClockAtTheFramesShift) {
  LoomingFrames frames;
  // The target's box in each frame, on the frames' clock (as RGB annotations are).
  std::vector<io::Box> boxes;
  for (int64_t t : frames.timestamps()) {
    io::Box b;
    b.t_us = t, b.track_id = 1, b.label = "plane", b.camera = "rgb";
    b.w = b.h = 200 * Scale(t);
    b.x = 319.5 - b.w / 2, b.y = 239.5 - b.h / 2;
    boxes.push_back(b);
  }
  auto track = BoxTrack::FromBoxes(boxes, "rgb", 1);
  ASSERT_TRUE(track.ok()) << track.status().message();
  TtcInputs in;
  in.undistorter = motion::Undistorter(640, 480, motion::PixelFrame::ImageCentre(640, 480));
  in.track = BoxTrack::Fixed(Rect{0, 0, 640, 480});
  in.frames = &frames;
  in.frames_shift_us = 120000;  // the frames' clock runs 120 ms behind the events'
  in.rgb_track = *track;
  TtcRunOptions opt;
  opt.method = TtcMethod::kRgb;
  TtcRunner runner(in, opt);
  // At 540 ms on the event clock the latest frame is the one stamped 400 ms, shown at 520 ms.
  auto e = runner.Single(0, 540000);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->t_us, 520000);
  EXPECT_EQ(e->window_end_us, 520000);
  EXPECT_LT(e->window_begin_us, e->window_end_us);
  EXPECT_TRUE(e->valid);
  // The scale change gives the divergence only: no focus of expansion to report or draw.
  EXPECT_FALSE(e->has_foe);
  const std::string row = TtcCsvRow(*e);
  EXPECT_NE(row.find(",,,"), std::string::npos) << row;  // a_x and a_y empty, a_z given
  EXPECT_EQ(row.find(",0,0,"), std::string::npos) << row;
  // (s - 1) / dt between two frames of this zoom is exactly 1 / TTC at the later one.
  EXPECT_NEAR(e->ttc_s, kTtcAtZero - 0.4, 0.03 * (kTtcAtZero - 0.4));
  // Without the shift, the latest frame at 540 ms is the one stamped 500 ms.
  in.frames_shift_us = 0;
  TtcRunner unshifted(in, opt);
  auto f = unshifted.Single(0, 540000);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->t_us, 500000);  // the frame stamped 500 ms, at 500 ms
  EXPECT_NEAR(f->ttc_s, kTtcAtZero - 0.5, 0.03 * (kTtcAtZero - 0.5));
}

}  // namespace
}  // namespace saccade::ttc
