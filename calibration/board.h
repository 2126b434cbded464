// Description of a planar checkerboard calibration target.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/core/options.h"
#include "engine/core/status.h"

namespace saccade::calib {

struct CheckerboardOptions {
  int inner_cols = 9;       // inner corners along a row (OpenCV pattern width)
  int inner_rows = 6;       // inner corners along a column (OpenCV pattern height)
  double square_m = 0.025;  // side of one square, metres (or the board's own unit)

  static const OptionFields<CheckerboardOptions>& Fields();
  Status Check() const;

  // Parses "COLSxROWS" (inner corners), e.g. "9x6".
  static Result<CheckerboardOptions> Parse(const std::string& cols_x_rows, double square_m);

  // Corner positions on the board plane (z = 0), row-major starting at the first
  // inner corner, in the order OpenCV's detectors return them.
  std::vector<Eigen::Vector3d> corner_positions() const;
};

}  // namespace saccade::calib
