// libFuzzer target of the other files users hand to Saccade (SACCADE_FUZZ_KIND):
// session files, rig files (Saccade JSON, OpenCV YAML, Kalibr camchain), box
// lists (CSV, Gen1 / 1Mpx .npy), IMU / odometry CSV, TTC series, COCO files
// (ground truth and detections, then evaluated), annotations (every format
// Saccade reads, then written in every format, and the journal) and HOG-SVM
// detector models (then run on a small image). The first
// byte picks the variant, the rest is the file. Any outcome but a crash, a leak
// or a hang is fine.
#include <cstdint>
#include <string>

#include <filesystem>

#include "calibration/rig_files.h"
#include "engine/annot/annotation_store.h"
#include "engine/annot/formats.h"
#include "engine/detect/hog_svm.h"
#include "engine/eval/coco.h"
#include "engine/eval/coco_json.h"
#include "engine/io/boxes.h"
#include "engine/io/sensors.h"
#include "engine/io/ttc_series.h"
#include "engine/session/session_file.h"
#include "engine/ttc/ttc_batches.h"
#include "tests/fuzz/fuzz_input.h"

using namespace saccade;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const int variant = data[0];
  ++data;
  --size;
  const std::string kind = SACCADE_FUZZ_KIND;
  if (kind == "session") {
    (void)ReadSessionFile(fuzz::WriteInput(data, size, "input.saccade"));
  } else if (kind == "rig") {
    static const char* names[] = {"rig.json", "rig.yaml", "camchain.yaml"};
    (void)calib::ReadRigFile(fuzz::WriteInput(data, size, names[variant % 3]));
  } else if (kind == "boxes") {
    if (variant % 2) (void)io::ReadBoxesNpy(fuzz::WriteInput(data, size, "boxes.npy"));
    else (void)io::ReadBoxesCsv(fuzz::WriteInput(data, size, "boxes.csv"));
  } else if (kind == "coco") {
    // Odd: the input is the ground truth, evaluated against itself; even: the
    // input is the detections, against a fixed ground truth.
    const std::string path = fuzz::WriteInput(data, size, "coco.json");
    eval::CocoData d;
    if (variant % 2) {
      auto gt = eval::ReadCocoGroundTruth(path);
      if (!gt.ok()) return 0;
      d = std::move(gt).value();
      if (!eval::ReadCocoDetections(path, &d).ok()) return 0;
    } else {
      d.image_ids = {1, 2};
      d.category_ids = {1, 2};
      d.gt = {{1, 1, 1, {10, 10, 50, 40}, 2000, false}, {2, 2, 2, {0, 0, 300, 200}, 60000, true}};
      if (!eval::ReadCocoDetections(path, &d).ok()) return 0;
    }
    auto ev = eval::EvaluateCoco(d);
    if (ev.ok()) (void)eval::CocoEvaluationJson(*ev, d);
  } else if (kind == "annot") {
    // 0 CVAT XML, 1 COCO, 2 Saccade JSON, 3 box .npy, 4 boxes CSV, 5 MOT gt.txt,
    // 6 a YOLO label file, 7 a journal over an absent file.
    static const char* names[] = {"a.xml", "coco.json", "a.json", "a_bbox.npy", "boxes.csv", "gt.txt"};
    namespace fs = std::filesystem;
    const int v = variant % 8;
    std::string path;
    annot::ImportOptions opt;
    opt.width = 100, opt.height = 100;
    if (v < 6) {
      path = fuzz::WriteInput(data, size, names[v]);
    } else if (v == 6) {
      const fs::path root = fuzz::InputDir() / "yolo";
      fs::create_directories(root / "obj_train_data");
      fuzz::WriteInput(reinterpret_cast<const uint8_t*>("a\nb\n"), 4, "yolo/obj.names");
      fuzz::WriteInput(data, size, "yolo/obj_train_data/frame_000000.txt");
      path = root.string();
    } else {
      const std::string base = (fuzz::InputDir() / "j.json").string();
      fs::remove(base);
      fuzz::WriteInput(data, size, "j.json.journal");
      auto r = annot::RecoverJournal(base);
      if (r.ok()) (void)annot::AnnotationStats(r->annotations);
      return 0;
    }
    auto r = annot::ImportAnnotations(path, opt);
    if (!r.ok()) return 0;
    (void)annot::AnnotationStats(r->annotations);
    const std::string out = fs::path(path).parent_path().string() + "/out";
    for (annot::Format f : {annot::Format::kSaccade, annot::Format::kCoco, annot::Format::kCvatVideo,
                            annot::Format::kYolo, annot::Format::kMot, annot::Format::kNpy, annot::Format::kBoxesCsv}) {
      annot::ExportOptions eo;
      eo.camera = r->annotations.objects.empty() ? "" : r->annotations.objects.front().camera;
      (void)annot::ExportAnnotations(r->annotations, out + "." + annot::FormatName(f), f, eo);
    }
  } else if (kind == "model") {
    auto m = detect::LoadHogSvm(fuzz::WriteInput(data, size, "model.json"));
    if (!m.ok()) return 0;
    const cv::Mat image(40 + variant % 64, 48 + variant % 32, CV_8UC3, cv::Scalar(variant, 90, 200));
    auto det = detect::MakeHogSvmDetector(std::move(m).value());
    (void)det->Detect(image);
    (void)det->Classify(image, cv::Rect2d(3, 4, 20 + variant % 30, 25));
  } else if (kind == "series") {
    const std::string path = fuzz::WriteInput(data, size, "series.csv");
    switch (variant % 4) {
      case 0: (void)io::ReadImuCsv(path); break;
      case 1: (void)io::ReadOdometryCsv(path); break;
      case 2: {
        auto d = ttc::ReadDivergenceCsv(path);
        if (d.ok()) (void)d->at(0, 500000);
        break;
      }
      default: (void)io::ReadTtcCsv(path); break;
    }
  }
  return 0;
}
