// PNG files written at the speed of the simulator that makes them. OpenCV's
// writer (libpng over zlib) takes about 50 ms for a 1920x1200 colour frame with
// sensor noise, of which zlib's Huffman coding is most; this writer filters each
// row against the one above ("up") and compresses with ISA-L's level-1 deflate,
// about twice as fast for files a tenth larger, or with Huffman codes alone, faster
// again and as small as zlib for noisy frames (docs/PERFORMANCE.md). The file
// is a plain PNG (one IHDR, IDAT chunks, IEND) that any decoder reads.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "engine/core/status.h"

namespace saccade::io {

struct PngOptions {
  // Write past the page cache (O_DIRECT where the file system allows it): for
  // files made in bulk that are not read back at once (a generated sequence's frames).
  bool past_page_cache = false;
  // Code the filtered rows with Huffman codes alone (deflate_literals.h) instead of
  // ISA-L's matching: for images with noise in every pixel, whose rows hold no
  // repeats to find (a simulated camera's frames), about as small and faster. Flat
  // images (masks, depth maps) are several times larger so.
  bool literals_only = false;
};

// Writes `image` (CV_8UC1 grey, CV_8UC3 BGR, CV_8UC4 BGRA or CV_16UC1 grey) to
// `path` as a PNG, atomically (a failure leaves no file behind and what was at
// `path` as it was). InvalidArgument for an empty image or another type.
Status WritePng(const std::string& path, const cv::Mat& image, const PngOptions& options = {});

}  // namespace saccade::io
