// saccade-cli annot convert IN OUT [--to FORMAT]: annotations from any format
// Saccade reads (detected from the content) into another; what either side
// could not carry is printed as notes. saccade-cli annot stats FILE: objects,
// tracks, shapes, keyframes and boxes per label.
#include <filesystem>

#include "app/cli/commands.h"
#include "engine/annot/formats.h"
#include "engine/annot/frame_sampling.h"
#include "engine/session/sequence.h"

namespace saccade::cli {

namespace {

// The format an output path asks for by its extension (.json is Saccade's own).
std::optional<annot::Format> FormatFromExtension(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".json") return annot::Format::kSaccade;
  if (ext == ".xml") return annot::Format::kCvatVideo;
  if (ext == ".npy") return annot::Format::kNpy;
  if (ext == ".csv") return annot::Format::kBoxesCsv;
  return std::nullopt;
}

const char* kFormats = "saccade, coco, cvat-video, yolo, mot, npy, csv";

class AnnotCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("annot", "Convert and inspect bounding-box annotations");
    sub_->require_subcommand(1);
    convert_ = sub_->add_subcommand("convert", "Convert annotations between formats");
    convert_->add_option("input", in_, "Annotations: Saccade JSON, COCO, CVAT video XML, YOLO or MOT folder, box .npy, boxes CSV")
        ->required();
    convert_->add_option("output", out_, "Output file (a folder for yolo and mot)")->required();
    convert_->add_option("--to", to_, std::string("Output format: ") + kFormats + " (default: from the extension)");
    convert_->add_option("--from", from_, "Input format, when detection from the content is not wanted");
    convert_->add_option("--camera", camera_,
                         "The camera to write (frame formats hold one); with a file that names cameras, its rows of "
                         "that camera only; else the camera imports go on");
    convert_->add_option("--session", session_,
                         "Session whose rig (else recording or frames) gives the image size COCO, CVAT and YOLO store");
    convert_->add_flag("--allow-outside-paths", allow_outside_,
                       "Let --session reach files outside its folder");
    stats_ = sub_->add_subcommand("stats", "Objects, tracks, shapes, keyframes and boxes per label");
    stats_->add_option("file", stats_in_, "Annotations in any format Saccade reads")->required();
    for (CLI::App* c : {convert_, stats_}) {
      c->add_option("--frame-period-us", period_us_, "Frame spacing for files that carry no times")->capture_default_str();
      c->add_option("--width", width_, "Image width: of YOLO files without frames.json, and of the images written");
      c->add_option("--height", height_, "Image height: of YOLO files without frames.json, and of the images written");
    }
  }

  // The image size of `camera` in the session: its rig's camera, else the events'
  // sensor (event) or the frames' size (rgb).
  Result<std::pair<int, int>> SessionImageSize(const std::string& camera) {
    io::OpenOptions oo;
    oo.allow_outside_paths = allow_outside_;
    auto seq = LoadSequence(session_, oo);
    if (!seq.ok()) return seq.status();
    const Sequence& q = **seq;
    if (q.rig) {
      const CameraModel& c = camera == "rgb" ? q.rig->rgb_camera : q.rig->event_camera;
      if (c.width() > 0) return std::make_pair(c.width(), c.height());
    }
    if (camera == "rgb" && q.frames && q.frames->width() > 0) return std::make_pair(q.frames->width(), q.frames->height());
    if (camera != "rgb" && q.events && q.events->info.width > 0)
      return std::make_pair(q.events->info.width, q.events->info.height);
    return Status::InvalidArgument(session_ + ": the session gives no image size for camera '" + camera +
                                   "': give --width and --height");
  }

  int Run() override {
    annot::ImportOptions io;
    io.camera = camera_;
    io.frame_period_us = period_us_;
    io.width = width_;
    io.height = height_;
    if (period_us_ <= 0) return Fail(Status::InvalidArgument("--frame-period-us must be positive"));
    if (stats_->parsed()) {
      auto r = annot::ImportAnnotations(stats_in_, io);
      if (!r.ok()) return Fail(r.status());
      for (const auto& n : r->notes) ctx_.err << "note: " << n << "\n";
      ctx_.out << annot::AnnotationStats(r->annotations);
      return kExitOk;
    }
    std::optional<annot::Format> to = to_.empty() ? FormatFromExtension(out_) : annot::ParseFormat(to_);
    if (!to)
      return Fail(Status::InvalidArgument(to_.empty() ? "cannot tell the output format from '" + out_ + "': give --to (" +
                                                            kFormats + ")"
                                                      : "--to: unknown format '" + to_ + "' (" + kFormats + ")"));
    Result<annot::ImportResult> r = Status::Failure("no input");
    if (from_.empty()) {
      r = annot::ImportAnnotations(in_, io);
    } else {
      auto from = annot::ParseFormat(from_);
      if (!from) return Fail(Status::InvalidArgument("--from: unknown format '" + from_ + "' (" + kFormats + ")"));
      r = annot::ImportAnnotations(in_, *from, io);
    }
    if (!r.ok()) return Fail(r.status());
    for (const auto& n : r->notes) ctx_.err << "note: reading: " << n << "\n";
    annot::ExportOptions eo;
    eo.camera = camera_;
    eo.width = width_;
    eo.height = height_;
    if ((width_ > 0) != (height_ > 0) || width_ < 0 || height_ < 0)
      return Fail(Status::InvalidArgument("--width and --height go together and must be positive"));
    if (!session_.empty() && width_ == 0) {
      auto cam = annot::ExportCamera(r->annotations, camera_);
      auto size = SessionImageSize(cam.ok() ? *cam : std::string("event"));
      if (!size.ok()) return Fail(size.status());
      eo.width = size->first;
      eo.height = size->second;
    }
    auto notes = annot::ExportAnnotations(r->annotations, out_, *to, eo);
    if (!notes.ok()) return Fail(notes.status());
    for (const auto& n : *notes) ctx_.err << "note: writing: " << n << "\n";
    ctx_.out << "wrote " << r->annotations.objects.size() << " objects to " << out_ << " (" << annot::FormatName(*to)
             << ")\n";
    return kExitOk;
  }

 private:
  CLI::App *convert_ = nullptr, *stats_ = nullptr;
  std::string in_, out_, to_, from_, camera_, stats_in_, session_;
  bool allow_outside_ = false;
  int64_t period_us_ = 33333;
  int width_ = 0, height_ = 0;
};

}  // namespace

std::unique_ptr<Command> MakeAnnotCommand(CommandContext ctx) { return std::make_unique<AnnotCommand>(ctx); }

}  // namespace saccade::cli
