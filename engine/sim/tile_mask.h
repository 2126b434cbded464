// A grid of square tiles over an image and the ones a render is to cast, for
// simulators that give each region of the image its own render times.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace saccade::sim {

// A tile's pixels: columns [x0, x1), rows [y0, y1).
struct TileRect {
  int x0, y0, x1, y1;
};

struct TileMask {
  int size = 0;  // tile side, pixels (the last column and row may be narrower)
  int cols = 0, rows = 0;
  std::vector<uint8_t> due;  // cols x rows, row-major: 1 = cast this tile

  TileMask() = default;
  TileMask(int width, int height, int tile_size)
      : size(tile_size),
        cols((width + tile_size - 1) / tile_size),
        rows((height + tile_size - 1) / tile_size),
        due(static_cast<size_t>(cols) * rows, 0) {}
  size_t tiles() const { return due.size(); }
  size_t count() const { return static_cast<size_t>(std::count(due.begin(), due.end(), uint8_t{1})); }
  bool all() const { return count() == due.size(); }
  void set_all(bool on) { std::fill(due.begin(), due.end(), static_cast<uint8_t>(on)); }
  // Whether pixel column x of pixel row y lies in a tile to cast.
  bool at(int x, int y) const { return due[static_cast<size_t>(y / size) * cols + x / size] != 0; }
  // Tile k's pixels in a width x height image (the grid's), cut at the image's edges.
  TileRect rect(size_t k, int width, int height) const {
    const int x0 = static_cast<int>(k % static_cast<size_t>(cols)) * size;
    const int y0 = static_cast<int>(k / static_cast<size_t>(cols)) * size;
    return TileRect{x0, y0, std::min(width, x0 + size), std::min(height, y0 + size)};
  }
};

}  // namespace saccade::sim
