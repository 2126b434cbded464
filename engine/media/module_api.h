// The table through which the engine (engine/core/media.cpp) calls the media
// module (engine/media/media_module.cpp, libsaccade_media.so). Both sides are
// built together, so C++ types cross it; the version guards against a module
// left over from another build.
#pragma once

#include <cstddef>
#include <string>

#include <opencv2/core.hpp>

namespace saccade::media {

struct ModuleApi {
  int version;
  bool (*read_image)(const char* path, int mode, cv::Mat* out);
  bool (*write_image)(const char* path, const cv::Mat& image, const int* params, size_t n, std::string* error);
  void* (*video_open)(const char* path, int* width, int* height);
  void (*video_close)(void* video);
  bool (*video_grab)(void* video);
  double (*video_position_ms)(void* video);
  bool (*video_seek)(void* video, size_t frame);
  bool (*video_read)(void* video, cv::Mat* out);
  void* (*writer_open)(const char* path, int fourcc, double fps, int width, int height, bool color);
  bool (*writer_write)(void* writer, const cv::Mat& frame);
  void (*writer_close)(void* writer);
};
inline constexpr int kModuleApiVersion = 1;
inline constexpr const char* kModuleFile = "libsaccade_media.so";
inline constexpr const char* kModuleEntry = "saccade_media_module";

}  // namespace saccade::media
