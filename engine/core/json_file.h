// Reading a JSON file with messages that say where it is wrong: the line and
// column of a syntax error, the path of an element of the wrong type.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/status.h"

namespace saccade {

// Parses `path`; a syntax error is reported as "PATH:LINE:COLUMN: ...".
Result<nlohmann::json> ReadJsonFile(const std::string& path);

// `j` as text, with bytes that are not UTF-8 (a Latin-1 file name, say)
// written as U+FFFD instead of throwing; indent < 0 is one line.
std::string DumpJson(const nlohmann::json& j, int indent = -1);
std::string DumpJson(const nlohmann::ordered_json& j, int indent = -1);

// Line and column (both 1-based) of a byte offset into `text`.
std::pair<size_t, size_t> LineColumnOf(const std::string& text, size_t byte);

}  // namespace saccade
