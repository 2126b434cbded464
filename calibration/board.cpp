#include "calibration/board.h"

#include <cstdio>

namespace saccade::calib {

const OptionFields<CheckerboardOptions>& CheckerboardOptions::Fields() {
  static const auto f = OptionFields<CheckerboardOptions>()
                            .add("inner_cols", &CheckerboardOptions::inner_cols, "corners",
                                 "inner corners along a row", 2, 200)
                            .add("inner_rows", &CheckerboardOptions::inner_rows, "corners",
                                 "inner corners along a column", 2, 200)
                            .add("square_m", &CheckerboardOptions::square_m, "m", "side of one square",
                                 1e-6, 1e3);
  return f;
}

Status CheckerboardOptions::Check() const {
  SACCADE_RETURN_IF_ERROR(Fields().CheckRanges(*this));
  if (inner_cols == inner_rows)
    return Status::InvalidArgument(
        "a square board (" + std::to_string(inner_cols) + "x" + std::to_string(inner_rows) +
        " inner corners) is ambiguous under 90-degree rotation: use different column and row counts");
  return Status::Ok();
}

Result<CheckerboardOptions> CheckerboardOptions::Parse(const std::string& s, double square_m) {
  int cols = 0, rows = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%dx%d%c", &cols, &rows, &tail) != 2)
    return Status::InvalidArgument("board '" + s + "' must be COLSxROWS of inner corners, e.g. 9x6");
  CheckerboardOptions b;
  b.inner_cols = cols;
  b.inner_rows = rows;
  b.square_m = square_m;
  SACCADE_RETURN_IF_ERROR(b.Check());
  return b;
}

std::vector<Eigen::Vector3d> CheckerboardOptions::corner_positions() const {
  std::vector<Eigen::Vector3d> p;
  p.reserve(static_cast<size_t>(inner_cols) * inner_rows);
  for (int r = 0; r < inner_rows; ++r)
    for (int c = 0; c < inner_cols; ++c) p.emplace_back(c * square_m, r * square_m, 0.0);
  return p;
}

}  // namespace saccade::calib
