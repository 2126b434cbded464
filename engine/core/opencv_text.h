// Reading a file meant for OpenCV's FileStorage safely: its parser allocates a
// matrix from the declared rows x cols before reading the data, so a damaged
// file could ask for gigabytes.
#pragma once

#include <cstddef>
#include <string>

#include "engine/core/status.h"

namespace saccade {

// The file's text when it is at most max_bytes long and every "rows:" and
// "cols:" is a plain number up to max_dim; otherwise an error naming the byte.
// The caller hands the text to cv::FileStorage (READ | MEMORY): read once.
Result<std::string> ReadCheckedOpenCvText(const std::string& path, int max_dim, size_t max_bytes,
                                          const std::string& what);

}  // namespace saccade
