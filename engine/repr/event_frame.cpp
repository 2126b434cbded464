#include "engine/repr/event_frame.h"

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
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(c.background[0], c.background[1], c.background[2]));
  for (const Event& e : events) {
    if (e.x >= width || e.y >= height) continue;
    img.at<cv::Vec3b>(e.y, e.x) = e.polarity ? c.on : c.off;
  }
  return img;
}

}  // namespace saccade::repr
