#include "engine/core/media.h"
#include "engine/media/module_api.h"

#include <dlfcn.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

namespace saccade::media {

namespace {

namespace fs = std::filesystem;

struct Loaded {
  const ModuleApi* api = nullptr;
  std::string error;
};

// $SACCADE_MEDIA_MODULE, else lib/saccade beside an installed bin/, else the
// build tree's module (its path is compiled in), else the library search path.
// (Not the executable's RUNPATH alone: under a sanitizer whose runtime is a
// shared library, dlopen is called from that library and searches its paths.)
const Loaded& Load() {
  static Loaded loaded;
  static std::once_flag once;
  std::call_once(once, [] {
    std::vector<std::string> tried;
    if (const char* p = std::getenv("SACCADE_MEDIA_MODULE"); p && *p) {
      tried.push_back(p);
    } else {
      std::error_code ec;
      const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
      const fs::path installed = exe.parent_path().parent_path() / "lib" / "saccade" / kModuleFile;
      if (!ec && fs::exists(installed, ec)) tried.push_back(installed.string());
#ifdef SACCADE_MEDIA_BUILD_MODULE
      tried.push_back(SACCADE_MEDIA_BUILD_MODULE);
#endif
      tried.push_back(kModuleFile);
    }
    std::string errors;
    for (const std::string& path : tried) {
      void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        const char* e = ::dlerror();
        errors += (errors.empty() ? "" : "; ") + std::string(e ? e : path.c_str());
        continue;
      }
      using Entry = const ModuleApi* (*)();
      auto entry = reinterpret_cast<Entry>(::dlsym(handle, kModuleEntry));
      const ModuleApi* api = entry ? entry() : nullptr;
      if (!api || api->version != kModuleApiVersion) {
        errors += (errors.empty() ? "" : "; ") + path + ": not a Saccade media module of this version";
        continue;
      }
      loaded.api = api;
      return;
    }
    loaded.error = std::string("image and video support is not available (") + kModuleFile +
                   " did not load: " + errors + ")";
  });
  return loaded;
}

class ModuleVideoReader final : public VideoReader {
 public:
  ModuleVideoReader(const ModuleApi* api, void* v, int w, int h) : api_(api), v_(v), w_(w), h_(h) {}
  ~ModuleVideoReader() override { api_->video_close(v_); }
  int width() const override { return w_; }
  int height() const override { return h_; }
  bool grab() override { return api_->video_grab(v_); }
  double position_ms() const override { return api_->video_position_ms(v_); }
  bool seek(size_t i) override { return api_->video_seek(v_, i); }
  bool read(cv::Mat* frame) override { return api_->video_read(v_, frame); }

 private:
  const ModuleApi* api_;
  void* v_;
  int w_, h_;
};

class ModuleVideoWriter final : public VideoWriter {
 public:
  ModuleVideoWriter(const ModuleApi* api, void* w) : api_(api), w_(w) {}
  ~ModuleVideoWriter() override { api_->writer_close(w_); }
  bool write(const cv::Mat& frame) override { return api_->writer_write(w_, frame); }

 private:
  const ModuleApi* api_;
  void* w_;
};

}  // namespace

Status Available() {
  const Loaded& l = Load();
  return l.api ? Status::Ok() : Status::Unsupported(l.error);
}

Result<cv::Mat> ReadImage(const std::string& path, ImageMode mode) {
  const Loaded& l = Load();
  if (!l.api) return Status::Unsupported(l.error);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Status::NotFound(path + ": no such file");
  cv::Mat m;
  const int code = mode == ImageMode::kGray ? 1 : mode == ImageMode::kColor ? 2 : 0;
  if (!l.api->read_image(path.c_str(), code, &m)) return Status::BadInput(path + ": not an image OpenCV can decode");
  return m;
}

Status WriteImage(const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
  const Loaded& l = Load();
  if (!l.api) return Status::Unsupported(l.error);
  std::string error;
  if (!l.api->write_image(path.c_str(), image, params.data(), params.size(), &error))
    return Status::IoError("cannot write " + path + ": " + error);
  return Status::Ok();
}

Result<std::unique_ptr<VideoReader>> OpenVideo(const std::string& path) {
  const Loaded& l = Load();
  if (!l.api) return Status::Unsupported(l.error);
  int w = 0, h = 0;
  void* v = l.api->video_open(path.c_str(), &w, &h);
  if (!v) return Status::BadInput(path + ": OpenCV cannot open this video");
  return std::unique_ptr<VideoReader>(new ModuleVideoReader(l.api, v, w, h));
}

Result<std::unique_ptr<VideoWriter>> CreateVideo(const std::string& path, const char* fourcc, double fps,
                                                 cv::Size size, bool color) {
  const Loaded& l = Load();
  if (!l.api) return Status::Unsupported(l.error);
  const int code = (fourcc[0] & 255) | (fourcc[1] & 255) << 8 | (fourcc[2] & 255) << 16 | (fourcc[3] & 255) << 24;
  void* w = l.api->writer_open(path.c_str(), code, fps, size.width, size.height, color);
  if (!w) return Status::IoError("cannot create video " + path + " (no encoder for '" + std::string(fourcc, 4) + "'?)");
  return std::unique_ptr<VideoWriter>(new ModuleVideoWriter(l.api, w));
}

}  // namespace saccade::media
