// Polarity images of an event window, in Metavision's display palettes
// (colours from OpenEB's colors_impl.h, see docs/FORMATS.md): each pixel shows
// the polarity of its last event in the window.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "engine/core/event_span.h"
#include "engine/core/status.h"

namespace saccade::repr {

enum class Palette { kDark, kLight, kCoolWarm, kGray };

struct PaletteColors {
  cv::Vec3b background, on, off;  // BGR
};

PaletteColors ColorsOf(Palette p);
Result<Palette> ParsePalette(const std::string& name);  // dark, light, coolwarm, gray

// Draws `events` (already cut to the window) into a new width x height BGR image.
cv::Mat PolarityImage(const EventSpan& events, int width, int height, Palette palette);

}  // namespace saccade::repr
