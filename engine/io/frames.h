// Frame streams: RGB (or grey, or depth) images with timestamps, decoded on
// demand so long videos open instantly. Sources: video files through OpenCV
// (timestamps from the container or a side file), image folders with a
// timestamps file (the Event Camera Dataset's images.txt form), frames inside
// AEDAT4 files and HDF5 datasets (M3ED /ovc, MVSEC image_raw, Saccade /frames).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/status.h"

namespace saccade::io {

struct FrameOptions {
  std::string timestamps;     // side file of timestamps (one per frame; t_us or "t path" lines), "" = from the source
  std::string time_unit = "auto";  // of the side file: auto (fractional = s), s, ms, us
  std::string hdf5_dataset;   // HDF5: images dataset (N x H x W [x C]); "" = auto
  std::string hdf5_times;     // HDF5: timestamps dataset; "" = auto
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Timestamps of every frame, microseconds, non-decreasing.
  const std::vector<int64_t>& timestamps() const { return t_us_; }
  size_t size() const { return t_us_.size(); }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::string& kind() const { return kind_; }  // "video", "images", "aedat4", "hdf5"
  // Decodes frame i (8-bit grey or BGR, or 16-bit / float depth) as OpenCV stores it.
  virtual Result<cv::Mat> read(size_t index) = 0;

  // Index of the frame nearest in time to t_us (size() when empty).
  size_t nearest(int64_t t_us) const;
  // Index of the last frame at or before t_us, or size() if none.
  size_t at_or_before(int64_t t_us) const;

 protected:
  std::vector<int64_t> t_us_;
  int width_ = 0, height_ = 0;
  std::string kind_;
};

// Opens a video file, an image folder, an .aedat4 with a frame stream or an HDF5 file with images.
Result<std::unique_ptr<FrameSource>> OpenFrames(const std::string& path, const FrameOptions& options = {});

// Reads a timestamps file: one value per line ("t" or "t path"), unit as given
// (auto: fractional values are seconds, integers microseconds). Also returns
// the paths when lines carry them.
Status ReadTimestampFile(const std::string& path, const std::string& unit, std::vector<int64_t>* t_us,
                         std::vector<std::string>* paths);

// A depth frame in metres: 16-bit images times `scale_m` (e.g. 0.001 for mm), float images as they are.
// An 8-bit grey view of a frame (grey, BGR or BGRA; 16-bit scaled by 1/257), for
// detectors that want one channel.
cv::Mat Grey8(const cv::Mat& frame);

Result<cv::Mat> DepthMeters(const cv::Mat& raw, double scale_m);

}  // namespace saccade::io
