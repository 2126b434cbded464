// Assertions on screenshots: is a picture blank, which colours does a region hold.
#pragma once

#include <QColor>
#include <QImage>
#include <QRect>
#include <QSet>
#include <cstdlib>

namespace saccade::test {

// Number of distinct RGB colours in `rect` of `img` (whole image by default).
inline int DistinctColours(const QImage& img, QRect rect = QRect()) {
  if (rect.isNull()) rect = img.rect();
  QSet<QRgb> colours;
  for (int y = rect.top(); y <= rect.bottom(); ++y)
    for (int x = rect.left(); x <= rect.right(); ++x) colours.insert(img.pixel(x, y) & 0xFFFFFF);
  return colours.size();
}

// Fraction of pixels of `rect` within `tol` (per channel) of `c`.
inline double FractionNear(const QImage& img, QColor c, int tol, QRect rect = QRect()) {
  if (rect.isNull()) rect = img.rect();
  long hit = 0, all = 0;
  for (int y = rect.top(); y <= rect.bottom(); ++y) {
    for (int x = rect.left(); x <= rect.right(); ++x) {
      const QColor p = img.pixelColor(x, y);
      ++all;
      hit += std::abs(p.red() - c.red()) <= tol && std::abs(p.green() - c.green()) <= tol &&
             std::abs(p.blue() - c.blue()) <= tol;
    }
  }
  return all ? static_cast<double>(hit) / all : 0.0;
}

}  // namespace saccade::test
