// The module that holds OpenCV's imgcodecs and videoio (see engine/core/media.h).
// Everything here is a thin call into OpenCV; the engine reaches it through the
// table that saccade_media_module() returns.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "engine/media/module_api.h"

namespace {

using saccade::media::ModuleApi;

bool ReadImage(const char* path, int mode, cv::Mat* out) {
  const int flags = mode == 1 ? cv::IMREAD_GRAYSCALE : mode == 2 ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED;
  try {
    *out = cv::imread(path, flags);
  } catch (const std::exception&) {
    out->release();
  }
  return !out->empty();
}

// Why imwrite returned false. An extension without a writer throws instead, so a
// false is the file system's: a missing folder, a full disk, no permission.
std::string WriteFailure(const char* path, const cv::Mat& image) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return "its folder " + dir.string() + " does not exist";
  const fs::space_info space = fs::space(dir, ec);
  const double bytes = static_cast<double>(image.total() * image.elemSize());
  if (!ec && static_cast<double>(space.available) < bytes)
    return "the disk is full (" + std::to_string(space.available) + " bytes free for an image of " +
           std::to_string(static_cast<long long>(bytes)) + " bytes)";
  return "OpenCV could not write it (is the folder writable, the disk not full?)";
}

bool WriteImage(const char* path, const cv::Mat& image, const int* params, size_t n, std::string* error) {
  try {
    if (cv::imwrite(path, image, std::vector<int>(params, params + n))) return true;
    *error = WriteFailure(path, image);
  } catch (const std::exception& e) {
    *error = e.what();
  }
  return false;
}

void* VideoOpen(const char* path, int* width, int* height) {
  auto cap = std::make_unique<cv::VideoCapture>();
  try {
    if (!cap->open(path, cv::CAP_FFMPEG) && !cap->open(path)) return nullptr;
  } catch (const std::exception&) {
    return nullptr;
  }
  *width = static_cast<int>(cap->get(cv::CAP_PROP_FRAME_WIDTH));
  *height = static_cast<int>(cap->get(cv::CAP_PROP_FRAME_HEIGHT));
  return cap.release();
}
void VideoClose(void* v) { delete static_cast<cv::VideoCapture*>(v); }
bool VideoGrab(void* v) { return static_cast<cv::VideoCapture*>(v)->grab(); }
double VideoPositionMs(void* v) { return static_cast<cv::VideoCapture*>(v)->get(cv::CAP_PROP_POS_MSEC); }
bool VideoSeek(void* v, size_t i) {
  return static_cast<cv::VideoCapture*>(v)->set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(i));
}
bool VideoRead(void* v, cv::Mat* out) {
  try {
    return static_cast<cv::VideoCapture*>(v)->read(*out) && !out->empty();
  } catch (const std::exception&) {
    return false;
  }
}

void* WriterOpen(const char* path, int fourcc, double fps, int width, int height, bool color) {
  auto w = std::make_unique<cv::VideoWriter>();
  try {
    if (!w->open(path, fourcc, fps, cv::Size(width, height), color)) return nullptr;
  } catch (const std::exception&) {
    return nullptr;
  }
  return w.release();
}
bool WriterWrite(void* w, const cv::Mat& frame) {
  try {
    static_cast<cv::VideoWriter*>(w)->write(frame);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}
void WriterClose(void* w) { delete static_cast<cv::VideoWriter*>(w); }

const ModuleApi kApi = {saccade::media::kModuleApiVersion,
                        ReadImage,
                        WriteImage,
                        VideoOpen,
                        VideoClose,
                        VideoGrab,
                        VideoPositionMs,
                        VideoSeek,
                        VideoRead,
                        WriterOpen,
                        WriterWrite,
                        WriterClose};

}  // namespace

extern "C" __attribute__((visibility("default"))) const ModuleApi* saccade_media_module() { return &kApi; }
