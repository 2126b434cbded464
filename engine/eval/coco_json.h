// COCO files for the evaluator: a ground-truth dataset (images, annotations,
// categories) and detections given as a result list [{image_id, category_id,
// bbox, score}] or as a COCO-style dict whose "annotations" carry the boxes.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/status.h"
#include "engine/eval/coco.h"

namespace saccade::eval {

// Fills image_ids, category_ids, category_names and gt. Errors name the file
// and the element ("annotations[3].bbox: ...").
Result<CocoData> ReadCocoGroundTruth(const std::string& path);
Status ParseCocoGroundTruth(const nlohmann::json& j, const std::string& where, CocoData* out);

// Appends to out->dt. A missing score counts as 1 (annotations evaluated as detections).
Status ReadCocoDetections(const std::string& path, CocoData* out);
Status ParseCocoDetections(const nlohmann::json& j, const std::string& where, CocoData* out);

// Ground truth and detections in one file: a COCO dataset (images, categories,
// annotations) with the detections as a result list under "detections", plus
// `extra` members (the evaluation's parameters). Evaluations pool such files.
nlohmann::json CocoDataJson(const CocoData& data, const nlohmann::json& extra = nlohmann::json::object());
Result<CocoData> ReadCocoData(const std::string& path, nlohmann::json* whole = nullptr);

// Appends `part` to `pooled` as further images of one dataset: image and GT ids
// are renumbered so that no two parts share one; categories are matched by id.
void AppendCocoData(const CocoData& part, CocoData* pooled);

// "0.5:0.05:0.95" (numpy.linspace of the range, as pycocotools builds its
// thresholds) or a comma list "0.1,0.25,0.4".
Result<std::vector<double>> ParseIouThresholds(const std::string& spec);

// AP AP50 AP75 APs APm APl AR1 AR10 AR100 ARs ARm ARl, then per_iou (AP at
// each threshold, keyed by the threshold) and per_category.
nlohmann::json CocoEvaluationJson(const CocoEvaluation& ev, const CocoData& data);

}  // namespace saccade::eval
