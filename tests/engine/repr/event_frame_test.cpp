#include "engine/repr/event_frame.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace saccade::repr
