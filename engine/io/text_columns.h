// The column order of a text event file without a header, guessed from its
// values, and a preview of its first lines for an import dialog.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/core/status.h"
#include "engine/io/read_options.h"

namespace saccade::io {

struct ColumnGuess {
  std::array<int, 4> col = {0, 1, 2, 3};  // field index of t, x, y, p
  std::string columns = "t,x,y,p";        // the meaning of each field, as --columns takes it
  bool certain = false;                   // false: more than one order fits (or none); ask the user
  std::string why;
};

// From the data lines in [begin, end) (the first 2000): the time is the column
// that never decreases, the polarity the one with two values of {-1, 0, 1}, x and
// y the others in file order, swapped only when a sensor size (width, height > 0)
// tells them apart. The documented default t,x,y,p is kept whenever it fits.
ColumnGuess GuessTextColumns(const char* begin, const char* end, char sep, int width, int height);

// The first lines of a text file as an import dialog shows them: its separator,
// whether the first line is a header, the guessed order and time unit (what
// opening it with `options` would use).
struct TextPreview {
  std::vector<std::string> lines;  // up to max_lines, as they are in the file
  std::vector<std::vector<std::string>> fields;  // the same, split
  char separator = ',';
  bool header = false;
  ColumnGuess guess;
  std::string time_unit;  // "s", "ms" or "us"
};
Result<TextPreview> PreviewTextFile(const std::string& path, const ReadOptions& options, size_t max_lines = 12);

}  // namespace saccade::io
