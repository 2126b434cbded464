// Reading and writing annotations in the formats training and evaluation tools
// read: Saccade's JSON (lossless), COCO 1.0 detection JSON, CVAT for video 1.1
// XML, YOLO 1.1 (a folder), MOTChallenge (a folder with gt/gt.txt), the event
// datasets' box .npy, and the boxes CSV the detectors and the simulator write.
// Imports keep what the format carries and say what they could not map;
// exports say what the format could not hold.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/annot/annotation.h"
#include "engine/core/status.h"

namespace saccade::annot {

enum class Format { kSaccade, kCoco, kCvatVideo, kYolo, kMot, kNpy, kBoxesCsv };

const char* FormatName(Format f);  // saccade, coco, cvat-video, yolo, mot, npy, csv
std::optional<Format> ParseFormat(const std::string& name);
// From the content: a folder with obj.names (YOLO) or gt/gt.txt (MOT), the NPY
// magic, an XML document, JSON with Saccade's tag or COCO's keys, a CSV with
// the boxes header, or MOT rows.
Result<Format> DetectFormat(const std::string& path);

struct ImportOptions {
  std::string camera;                // objects go on this camera ("" = what the file says, else "event")
  int64_t frame_period_us = 33333;   // frame k at k * period when the file carries no times
  int width = 0, height = 0;         // image size when the file carries none (YOLO's normalised boxes)
};

struct ImportResult {
  Annotations annotations;
  std::vector<std::string> notes;  // what could not be mapped, or was assumed
};

struct ExportOptions {
  std::string camera;  // the camera to write (frame formats hold one; "" = the only one)
  // The written camera's image size (--width/--height, or from a session or
  // recording); 0 = the annotations'. COCO, CVAT and YOLO store the size and
  // refuse to write without one.
  int width = 0, height = 0;
};

Result<ImportResult> ImportAnnotations(const std::string& path, const ImportOptions& opt = {});
Result<ImportResult> ImportAnnotations(const std::string& path, Format f, const ImportOptions& opt = {});
// Returns what the format could not hold. Files are replaced atomically; a
// failed export leaves what was there.
Result<std::vector<std::string>> ExportAnnotations(const Annotations& a, const std::string& path, Format f,
                                                   const ExportOptions& opt = {});

// The formats one by one.
Result<ImportResult> ImportCoco(const std::string& path, const ImportOptions& opt);
Result<std::vector<std::string>> ExportCoco(const Annotations& a, const std::string& path, const ExportOptions& opt);
Result<ImportResult> ImportCvatVideo(const std::string& path, const ImportOptions& opt);
Result<std::vector<std::string>> ExportCvatVideo(const Annotations& a, const std::string& path,
                                                 const ExportOptions& opt);
Result<ImportResult> ImportYolo(const std::string& dir, const ImportOptions& opt);
Result<std::vector<std::string>> ExportYolo(const Annotations& a, const std::string& dir, const ExportOptions& opt);
Result<ImportResult> ImportMot(const std::string& path, const ImportOptions& opt);
Result<std::vector<std::string>> ExportMot(const Annotations& a, const std::string& dir, const ExportOptions& opt);
Result<ImportResult> ImportEventBoxes(const std::string& path, const ImportOptions& opt);  // .npy or boxes CSV
Result<std::vector<std::string>> ExportEventBoxes(const Annotations& a, const std::string& path, bool npy,
                                                  const ExportOptions& opt);

// The frame-times sidecar of the folder formats (frames.json): camera, image
// size and frame times, so a folder re-imports onto the same timeline.
Status WriteFramesSidecar(const std::string& dir, const CameraInfo& cam);
Result<CameraInfo> ReadFramesSidecar(const std::string& dir);  // NotFound when absent

// Per-label statistics, in label order then by name: objects, tracks, shapes,
// keyframes, and boxes on the camera's frames.
std::string AnnotationStats(const Annotations& a);

}  // namespace saccade::annot
