#include "engine/repr/event_frame.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace saccade::repr {
namespace {

const std::vector<Event> kEvents = {Event(100, 1, 1, 1), Event(200, 1, 1, 0), Event(300, 2, 0, 1),
                                    Event(900, 3, 2, 0), Event(1500, 0, 0, 1)};

TEST(EventFrameTest, PolarityImageShowsTheLastEventOfEachPixel) {
  const cv::Mat img = PolarityImage(EventSpan(kEvents.data(), 4), 4, 3, Palette::kDark);
  const PaletteColors c = ColorsOf(Palette::kDark);
  EXPECT_EQ(img.at<cv::Vec3b>(1, 1), c.off);  // ON then OFF: the last wins
  EXPECT_EQ(img.at<cv::Vec3b>(0, 2), c.on);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), c.background);
  // Metavision's dark palette: background 30,37,52, ON white, OFF 64,126,200 (RGB).
  EXPECT_EQ(c.background, cv::Vec3b(52, 37, 30));
  EXPECT_EQ(c.off, cv::Vec3b(200, 126, 64));
}

TEST(EventFrameTest, DisplayPolarityImageHasTheSamePixelsWithOpaqueAlpha) {
  // Events outside the sensor are skipped, as in PolarityImage.
  std::vector<Event> ev = kEvents;
  ev.push_back(Event(1600, 9, 1, 1));
  ev.push_back(Event(1700, 1, 7, 0));
  for (Palette p : {Palette::kDark, Palette::kLight, Palette::kCoolWarm, Palette::kGray}) {
    const EventSpan span(ev.data(), ev.size());
    const cv::Mat bgr = PolarityImage(span, 4, 3, p);
    const cv::Mat bgra = DisplayImage(Representation::kPolarity, span, 4, 3, 2000, 2000, p);
    ASSERT_EQ(bgra.type(), CV_8UC4);
    cv::Mat expected;
    cv::cvtColor(bgr, expected, cv::COLOR_BGR2BGRA);
    EXPECT_EQ(cv::norm(bgra, expected, cv::NORM_INF), 0) << static_cast<int>(p);
    // On little-endian machines a pixel is the 32-bit word 0xffRRGGBB.
    const cv::Vec3b on = ColorsOf(p).on;
    EXPECT_EQ(bgra.at<uint32_t>(0, 0), 0xff000000u | (on[2] << 16) | (on[1] << 8) | on[0]);
  }
  // The other representations are unchanged.
  const EventSpan span(kEvents.data(), kEvents.size());
  EXPECT_EQ(cv::norm(DisplayImage(Representation::kCount, span, 4, 3, 2000, 2000, Palette::kDark),
                     RepresentationImage(Representation::kCount, span, 4, 3, 2000, 2000, Palette::kDark), cv::NORM_INF),
            0);
}

TEST(EventFrameTest, CountMapCountsEventsPerPixel) {
  const cv::Mat m = CountMap(EventSpan(kEvents.data(), kEvents.size()), 4, 3);
  EXPECT_FLOAT_EQ(m.at<float>(1, 1), 2.0f);
  EXPECT_FLOAT_EQ(m.at<float>(2, 3), 1.0f);
  EXPECT_FLOAT_EQ(m.at<float>(2, 0), 0.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(cv::sum(m)[0]), 5.0f);
}

TEST(EventFrameTest, TimeSurfaceDecaysExponentiallyAndCarriesPolarity) {
  const EventSpan all(kEvents.data(), kEvents.size());
  const cv::Mat s = TimeSurface(all, 4, 3, 1000, 500.0, true);
  EXPECT_NEAR(s.at<float>(1, 1), -std::exp(-800.0 / 500.0), 1e-6);  // last event OFF at 200
  EXPECT_NEAR(s.at<float>(0, 2), std::exp(-700.0 / 500.0), 1e-6);
  EXPECT_NEAR(s.at<float>(2, 3), -std::exp(-100.0 / 500.0), 1e-6);
  EXPECT_FLOAT_EQ(s.at<float>(0, 0), 0.0f);  // its event at 1500 comes after t_ref
  const cv::Mat u = TimeSurface(all, 4, 3, 1000, 500.0, false);
  EXPECT_GT(u.at<float>(1, 1), 0.0f);
}

TEST(EventFrameTest, RepresentationsByName) {
  EXPECT_STREQ(RepresentationName(Representation::kTimeSurface), "time-surface");
  const cv::Mat img = RepresentationImage(Representation::kCount, EventSpan(kEvents.data(), kEvents.size()), 4, 3, 1000,
                                          1000, Palette::kDark);
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_NE(img.at<cv::Vec3b>(1, 1), img.at<cv::Vec3b>(2, 0));  // counted pixel differs from empty
  EXPECT_TRUE(ParsePalette("coolwarm").ok());
  EXPECT_FALSE(ParsePalette("rainbow").ok());
}

// Paper 000's linear time surface as a picture: an OFF edge sweeping right at
// 1 px/ms through a 20 ms window is blue where it passed before the window's
// midpoint, white at it, red after; pixels it never reached keep the background.
TEST(EventFrameTest, LinearTimeSurfaceImageColoursTimeAroundTheMidpoint) {
  std::vector<Event> ev;
  for (int t_ms = 0; t_ms <= 20; ++t_ms)
    for (int y = 0; y < 12; ++y) ev.emplace_back(t_ms * 1000, static_cast<uint16_t>(5 + t_ms), static_cast<uint16_t>(y), 0);
  std::sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.t_us < b.t_us; });
  const cv::Mat img = RepresentationImage(Representation::kLinearTimeSurface, EventSpan(ev.data(), ev.size()), 40, 12,
                                          20000, 20000, Palette::kDark);
  ASSERT_EQ(img.type(), CV_8UC3);
  const cv::Vec3b early = img.at<cv::Vec3b>(6, 7), mid = img.at<cv::Vec3b>(6, 15), late = img.at<cv::Vec3b>(6, 23);
  EXPECT_GT(early[0], early[2] + 60);  // BGR: blue before the midpoint
  EXPECT_GT(late[2], late[0] + 60);    // red after it
  EXPECT_GT(std::min({mid[0], mid[1], mid[2]}), 170);  // near white at it
  EXPECT_EQ(img.at<cv::Vec3b>(6, 38), cv::Vec3b(38, 27, 22));  // never reached
  EXPECT_STREQ(RepresentationName(Representation::kLinearTimeSurface), "linear-time-surface");
  EXPECT_EQ(*ParseRepresentation("linear-time-surface"), Representation::kLinearTimeSurface);
  EXPECT_FALSE(ParseRepresentation("sepia").ok());
}

}  // namespace
}  // namespace saccade::repr
