#include "engine/repr/event_frame.h"

#include "engine/repr/linear_time_surface.h"

#include <vector>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace saccade::repr {

PaletteColors ColorsOf(Palette p) {
  // Values are OpenEB's float RGB times 255, rounded; stored BGR.
  switch (p) {
    case Palette::kDark: return {cv::Vec3b(52, 37, 30), cv::Vec3b(255, 255, 255), cv::Vec3b(200, 126, 64)};
    case Palette::kLight: return {cv::Vec3b(255, 255, 255), cv::Vec3b(200, 126, 64), cv::Vec3b(52, 37, 30)};
    case Palette::kCoolWarm: return {cv::Vec3b(237, 224, 217), cv::Vec3b(117, 113, 255), cv::Vec3b(198, 123, 87)};
    case Palette::kGray: return {cv::Vec3b(128, 128, 128), cv::Vec3b(255, 255, 255), cv::Vec3b(0, 0, 0)};
  }
  return {};
}

Result<Palette> ParsePalette(const std::string& name) {
  if (name == "dark") return Palette::kDark;
  if (name == "light") return Palette::kLight;
  if (name == "coolwarm") return Palette::kCoolWarm;
  if (name == "gray" || name == "grey") return Palette::kGray;
  return Status::InvalidArgument("palette '" + name + "' is not one of dark, light, coolwarm, gray");
}

cv::Mat PolarityImage(const EventSpan& events, int width, int height, Palette palette) {
  const PaletteColors c = ColorsOf(palette);
  cv::Mat label(height, width, CV_8U, cv::Scalar(0));
  for (const Event& e : events) {
    if (e.x >= width || e.y >= height) continue;
    label.at<uint8_t>(e.y, e.x) = static_cast<uint8_t>(e.polarity ? 2 : 1);
  }
  const cv::Vec3b lut[3] = {c.background, c.off, c.on};
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    const uint8_t* l = label.ptr<uint8_t>(y);
    cv::Vec3b* o = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) o[x] = lut[l[x]];
  }
  return img;
}

cv::Mat PolarityImageBgra(const EventSpan& events, int width, int height, Palette palette) {
  const PaletteColors c = ColorsOf(palette);
  // Pixels as 32-bit words, so that the fill is a plain vectorised store (a 4-channel
  // cv::Scalar fill costs more than the scatter itself).
  const auto word = [](const cv::Vec3b& bgr) {
    uint32_t w = 0;
    const uint8_t bytes[4] = {bgr[0], bgr[1], bgr[2], 255};
    std::memcpy(&w, bytes, 4);
    return w;
  };
  cv::Mat img(height, width, CV_8UC4);  // continuous: allocated here
  auto* px = reinterpret_cast<uint32_t*>(img.data);
  std::fill(px, px + img.total(), word(c.background));
  const uint32_t colour[2] = {word(c.off), word(c.on)};
  for (const Event& e : events) {
    if (e.x >= width || e.y >= height) continue;
    px[static_cast<size_t>(e.y) * static_cast<size_t>(width) + e.x] = colour[e.polarity != 0];
  }
  return img;
}

cv::Mat CountMap(const EventSpan& events, int width, int height) {
  cv::Mat m = cv::Mat::zeros(height, width, CV_32F);
  for (const Event& e : events)
    if (e.x < width && e.y < height) m.at<float>(e.y, e.x) += 1.0f;
  return m;
}

cv::Mat CountImage(const EventSpan& events, int width, int height, int saturate) {
  const cv::Mat c = CountMap(events, width, height);
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float f = std::min(1.0f, c.at<float>(y, x) / static_cast<float>(std::max(1, saturate)));
      // Dark blue-grey to orange to white, Metavision's auxiliary colour in the middle.
      const float r = 30 + f * 225, g = 37 + f * f * 218, b = 52 + f * (f > 0.5f ? 203 : 56);
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(b), cv::saturate_cast<uint8_t>(g), cv::saturate_cast<uint8_t>(r));
    }
  return img;
}

cv::Mat TimeSurface(const EventSpan& events, int width, int height, int64_t t_ref, double tau, bool signed_pol) {
  cv::Mat last(height, width, CV_64F, cv::Scalar(-1e300));
  cv::Mat pol(height, width, CV_8S, cv::Scalar(0));
  for (const Event& e : events) {
    if (e.x >= width || e.y >= height || e.t_us > t_ref) continue;
    last.at<double>(e.y, e.x) = static_cast<double>(e.t_us);
    pol.at<int8_t>(e.y, e.x) = e.polarity;
  }
  cv::Mat s(height, width, CV_32F);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double t = last.at<double>(y, x);
      double v = t < -1e299 ? 0.0 : std::exp(-(static_cast<double>(t_ref) - t) / tau);
      if (signed_pol && pol.at<int8_t>(y, x) == 0) v = -v;
      s.at<float>(y, x) = static_cast<float>(v);
    }
  return s;
}

cv::Mat TimeSurfaceImage(const EventSpan& events, int width, int height, int64_t t_ref, double tau) {
  const cv::Mat s = TimeSurface(events, width, height, t_ref, tau, true);
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float v = s.at<float>(y, x);
      const float a = std::abs(v);
      // ON: towards CoolWarm's warm (255, 113, 117); OFF: towards its cool (87, 123, 198).
      const cv::Vec3f base(52, 37, 30), on(117, 113, 255), off(198, 123, 87);
      const cv::Vec3f c = base + ((v >= 0 ? on : off) - base) * a;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]), cv::saturate_cast<uint8_t>(c[2]));
    }
  return img;
}

const char* RepresentationName(Representation r) {
  switch (r) {
    case Representation::kPolarity: return "polarity";
    case Representation::kCount: return "count";
    case Representation::kTimeSurface: return "time-surface";
    case Representation::kLinearTimeSurface: return "linear-time-surface";
  }
  return "polarity";
}

Result<Representation> ParseRepresentation(const std::string& name) {
  for (Representation r : {Representation::kPolarity, Representation::kCount, Representation::kTimeSurface,
                           Representation::kLinearTimeSurface})
    if (name == RepresentationName(r)) return r;
  return Status::InvalidArgument("representation '" + name +
                                 "' is not one of polarity, count, time-surface, linear-time-surface");
}

cv::Mat RepresentationImage(Representation r, const EventSpan& window, int width, int height, int64_t t_ref,
                            int64_t window_us, Palette palette) {
  switch (r) {
    case Representation::kCount: return CountImage(window, width, height);
    case Representation::kTimeSurface:
      return TimeSurfaceImage(window, width, height, t_ref, std::max<double>(1.0, window_us / 3.0));
    case Representation::kLinearTimeSurface: return LinearTimeSurfaceImage(window, width, height);
    case Representation::kPolarity: break;
  }
  return PolarityImage(window, width, height, palette);
}

cv::Mat DisplayImage(Representation r, const EventSpan& window, int width, int height, int64_t t_ref,
                     int64_t window_us, Palette palette) {
  if (r == Representation::kPolarity) return PolarityImageBgra(window, width, height, palette);
  return RepresentationImage(r, window, width, height, t_ref, window_us, palette);
}

}  // namespace saccade::repr
