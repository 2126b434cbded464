// Image and video files through OpenCV's imgcodecs and videoio, loaded on first
// use. Those two modules pull in some 240 shared libraries (GDAL, FFmpeg,
// GStreamer, ...), whose loading and symbol binding cost every process about
// 0.17 s at start, whether it touches an image or not. They live in a module of
// their own (libsaccade_media.so, beside the build's or the installation's
// libraries) that is opened the first time an image or a video is read or
// written, so that `saccade-cli info` and the other event-only commands start
// in milliseconds.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/status.h"

namespace saccade::media {

enum class ImageMode { kUnchanged, kGray, kColor };

// The image at `path`; NotFound when there is no file, BadInput when it does not decode.
Result<cv::Mat> ReadImage(const std::string& path, ImageMode mode = ImageMode::kUnchanged);
// Writes `image` in the format its extension names; `params` as cv::imwrite's
// (cv::IMWRITE_* constants from <opencv2/imgcodecs.hpp>, a header-only use).
Status WriteImage(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {});

// A video file, read frame by frame.
class VideoReader {
 public:
  virtual ~VideoReader() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Advances one frame without decoding its pixels; false at the end.
  virtual bool grab() = 0;
  // The presentation time of the frame last grabbed or read, milliseconds.
  virtual double position_ms() const = 0;
  // The next read() returns frame i.
  virtual bool seek(size_t i) = 0;
  virtual bool read(cv::Mat* frame) = 0;
};
Result<std::unique_ptr<VideoReader>> OpenVideo(const std::string& path);

// A video file written frame by frame (FourCC as cv::VideoWriter::fourcc).
class VideoWriter {
 public:
  virtual ~VideoWriter() = default;
  virtual bool write(const cv::Mat& frame) = 0;
};
Result<std::unique_ptr<VideoWriter>> CreateVideo(const std::string& path, const char* fourcc, double fps, cv::Size size,
                                                 bool color = true);

// Whether the module loads (and why not). Callers need not ask first: every
// function above returns the same reason as an error.
Status Available();

}  // namespace saccade::media
