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

// j[key] when `j` is an object holding `key` as a T, else `fallback`. For reading
// files: json::value() throws when the key holds another type.
template <typename T>
T JsonValueOr(const nlohmann::json& j, const char* key, T fallback) {
  if (!j.is_object()) return fallback;
  const auto it = j.find(key);
  if (it == j.end()) return fallback;
  try {
    return it->get<T>();
  } catch (const nlohmann::json::exception&) {
    return fallback;
  }
}

// Line and column (both 1-based) of a byte offset into `text`.
std::pair<size_t, size_t> LineColumnOf(const std::string& text, size_t byte);

}  // namespace saccade
