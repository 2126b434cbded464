// A small reader of delimited text tables with a header line, for the sensor,
// odometry and box files (events have their own fast parser). Columns are
// looked up by name with aliases; every error names the file and line.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::io {

class CsvTable {
 public:
  // Reads `path`. Separator: comma, tab or blanks, detected from the header line.
  // Lines starting with '#' and blank lines are skipped. If the first line has no
  // letters, `default_header` names the columns instead.
  static Result<CsvTable> Read(const std::string& path, const std::vector<std::string>& default_header = {});

  size_t rows() const { return cells_.size(); }
  // Column index of the first of `aliases` present (case-insensitive), or -1.
  int column(const std::vector<std::string>& aliases) const;
  // Like column(), but a missing column is an error naming the aliases.
  Result<int> require(const std::vector<std::string>& aliases) const;

  const std::string& text(size_t row, int col) const { return cells_[row][static_cast<size_t>(col)]; }
  // The cell as a number; an error names the file, line and column.
  Result<double> number(size_t row, int col) const;
  size_t line(size_t row) const { return lines_[row]; }
  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }

 private:
  std::string path_;
  std::vector<std::string> header_;  // lower case
  std::vector<std::vector<std::string>> cells_;
  std::vector<size_t> lines_;
};

}  // namespace saccade::io
