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
// The same pixels as B, G, R, 255 (CV_8UC4): one 32-bit word 0xffRRGGBB per pixel
// on little-endian machines, which Qt's RGB32 images draw without conversion, and
// which the events are scattered into directly (no per-pixel label pass).
cv::Mat PolarityImageBgra(const EventSpan& events, int width, int height, Palette palette);

// Events per pixel in the window (CV_32F), and as a BGR heat image (0 = the
// palette's background, `saturate` events or more = full colour).
cv::Mat CountMap(const EventSpan& events, int width, int height);
cv::Mat CountImage(const EventSpan& events, int width, int height, int saturate = 4);

// Exponential time surface at t_ref: exp(-(t_ref - t_last) / tau) of each pixel's
// last event (CV_32F, 0 where none), signed by that event's polarity when
// `signed_by_polarity` (ON positive). Events after t_ref are ignored.
cv::Mat TimeSurface(const EventSpan& events, int width, int height, int64_t t_ref_us, double tau_us,
                    bool signed_by_polarity);
// A time surface as an image: ON warm, OFF cool, brightness by recency.
cv::Mat TimeSurfaceImage(const EventSpan& events, int width, int height, int64_t t_ref_us, double tau_us);

enum class Representation { kPolarity, kCount, kTimeSurface, kLinearTimeSurface };
// "polarity", "count", "time-surface", "linear-time-surface"
const char* RepresentationName(Representation r);
Result<Representation> ParseRepresentation(const std::string& name);
// The window drawn in representation `r` (t_ref = end of the window).
cv::Mat RepresentationImage(Representation r, const EventSpan& window, int width, int height, int64_t t_ref_us,
                            int64_t window_us, Palette palette);
// For display: as RepresentationImage, but the polarity image as PolarityImageBgra.
cv::Mat DisplayImage(Representation r, const EventSpan& window, int width, int height, int64_t t_ref_us,
                     int64_t window_us, Palette palette);

}  // namespace saccade::repr
