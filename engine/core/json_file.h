// Reading a JSON file with messages that say where it is wrong: the line and
// column of a syntax error, the path of an element of the wrong type.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/status.h"

namespace saccade {

// Parses `path`; a syntax error is reported as "PATH:LINE:COLUMN: ...".
Result<nlohmann::json> ReadJsonFile(const std::string& path);

// Line and column (both 1-based) of a byte offset into `text`.
std::pair<size_t, size_t> LineColumnOf(const std::string& text, size_t byte);

}  // namespace saccade
