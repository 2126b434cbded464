// gMock matchers for Eigen values: EXPECT_THAT(v, EigenNear(expected, 1e-9)).
#pragma once

#include <gmock/gmock.h>

#include <Eigen/Core>
#include <sstream>

namespace saccade::test {

// Element-wise |a - b| <= tol, same shape.
MATCHER_P2(EigenNear, expected, tol, "is element-wise within " + ::testing::PrintToString(tol) + " of the expected") {
  if (arg.rows() != expected.rows() || arg.cols() != expected.cols()) {
    *result_listener << "shape " << arg.rows() << "x" << arg.cols() << " vs " << expected.rows() << "x"
                     << expected.cols();
    return false;
  }
  const double err = (arg - expected).cwiseAbs().maxCoeff();
  if (err > tol) {
    std::ostringstream os;
    os << "max abs difference " << err << "\nactual:\n" << arg << "\nexpected:\n" << expected;
    *result_listener << os.str();
    return false;
  }
  return true;
}

}  // namespace saccade::test
