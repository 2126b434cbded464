// Saccade's own annotation file (JSON, lossless): labels with their attribute
// specifications, cameras with their frame times, and every object with all of
// its keyframes and flags.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/annot/annotation.h"
#include "engine/core/status.h"

namespace saccade::annot {

inline constexpr const char* kSaccadeFormatTag = "saccade-annotations";

nlohmann::json ToJson(const Annotations& a);
nlohmann::json ToJson(const Object& o);
nlohmann::json ToJson(const std::vector<Label>& labels);
nlohmann::json ToJson(const std::vector<CameraInfo>& cameras);

// Errors name the element: "objects[2].keyframes[0].box: expected 4 numbers".
Result<Annotations> AnnotationsFromJson(const nlohmann::json& j, const std::string& where);
Result<Object> ObjectFromJson(const nlohmann::json& j, const std::string& where);
Result<std::vector<Label>> LabelsFromJson(const nlohmann::json& j, const std::string& where);
Result<std::vector<CameraInfo>> CamerasFromJson(const nlohmann::json& j, const std::string& where);

// The file's text: the format tag first, then 2-space indented with sorted keys,
// so equal annotations give equal bytes.
std::string FormatSaccadeJson(const Annotations& a);
Result<Annotations> ReadSaccadeJson(const std::string& path);

}  // namespace saccade::annot
