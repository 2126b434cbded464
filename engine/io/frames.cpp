#include "engine/io/frames.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "engine/core/mapped_file.h"
#include "engine/core/media.h"
#include "engine/io/aedat4/frame_generated.h"
#include "engine/io/aedat4_format.h"
#include "engine/io/hdf5_util.h"
#include "engine/io/isolated_reader.h"
#include "engine/io/reader.h"

namespace saccade::io {

namespace fs = std::filesystem;

size_t FrameSource::nearest(int64_t t) const {
  if (t_us_.empty()) return 0;
  const auto it = std::lower_bound(t_us_.begin(), t_us_.end(), t);
  if (it == t_us_.begin()) return 0;
  if (it == t_us_.end()) return t_us_.size() - 1;
  const size_t i = static_cast<size_t>(it - t_us_.begin());
  return (t - t_us_[i - 1] <= t_us_[i] - t) ? i - 1 : i;
}

size_t FrameSource::at_or_before(int64_t t) const {
  const auto it = std::upper_bound(t_us_.begin(), t_us_.end(), t);
  if (it == t_us_.begin()) return t_us_.size();
  return static_cast<size_t>(it - t_us_.begin()) - 1;
}

Status ReadTimestampFile(const std::string& path, const std::string& unit, std::vector<int64_t>* t_us,
                         std::vector<std::string>* paths) {
  std::ifstream f(path);
  if (!f) return Status::NotFound(path + ": cannot open timestamps file");
  std::vector<std::string> values;
  std::string line;
  size_t line_no = 0;
  std::vector<size_t> lines;
  while (std::getline(f, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line[b] == '#') continue;
    std::istringstream is(line);
    std::string t, p;
    is >> t;
    if (!t.empty() && t.back() == ',') t.pop_back();
    is >> p;
    values.push_back(t);
    lines.push_back(line_no);
    if (paths) paths->push_back(p);
  }
  std::string u = unit;
  if (u == "auto") {
    u = "us";
    for (const auto& v : values)
      if (v.find_first_of(".eE") != std::string::npos) u = "s";
  }
  const double scale = u == "s" ? 1e6 : u == "ms" ? 1e3 : 1.0;
  t_us->clear();
  for (size_t i = 0; i < values.size(); ++i) {
    char* end = nullptr;
    const double v = std::strtod(values[i].c_str(), &end);
    if (end == values[i].c_str() || *end != '\0')
      return Status::BadInput(path + ": line " + std::to_string(lines[i]) + ": '" + values[i] + "' is not a time");
    const int64_t us = std::llround(v * scale);
    if (!t_us->empty() && us < t_us->back())
      return Status::BadInput(path + ": line " + std::to_string(lines[i]) + ": time goes backwards");
    t_us->push_back(us);
  }
  if (t_us->empty()) return Status::BadInput(path + ": no timestamps");
  return Status::Ok();
}

Result<cv::Mat> DepthMeters(const cv::Mat& raw, double scale_m) {
  cv::Mat out;
  if (raw.type() == CV_16UC1) {
    raw.convertTo(out, CV_32F, scale_m);
  } else if (raw.type() == CV_32FC1) {
    out = raw;
  } else if (raw.type() == CV_64FC1) {
    raw.convertTo(out, CV_32F);
  } else {
    return Status::BadInput("a depth image must be one channel of 16-bit integers or floats");
  }
  return out;
}

namespace {

// ------------------------------------------------------------------ video
class VideoSource final : public FrameSource {
 public:
  static Result<std::unique_ptr<FrameSource>> Open(const std::string& path, const FrameOptions& o) {
    std::unique_ptr<VideoSource> s(new VideoSource());
    s->kind_ = "video";
    s->path_ = path;
    auto video = media::OpenVideo(path);
    if (!video.ok()) return video.status();
    s->cap_ = std::move(*video);
    s->width_ = s->cap_->width();
    s->height_ = s->cap_->height();
    if (!o.timestamps.empty()) {
      SACCADE_RETURN_IF_ERROR(ReadTimestampFile(o.timestamps, o.time_unit, &s->t_us_, nullptr));
    } else {
      // The container's presentation times: walk the stream once without decoding pixels.
      while (s->cap_->grab()) s->t_us_.push_back(std::llround(s->cap_->position_ms() * 1000.0));
      if (s->t_us_.empty()) return Status::BadInput(path + ": the video holds no frames");
      for (size_t i = 1; i < s->t_us_.size(); ++i) s->t_us_[i] = std::max(s->t_us_[i], s->t_us_[i - 1]);
      s->cap_->seek(0);
      s->next_ = 0;
    }
    return std::unique_ptr<FrameSource>(std::move(s));
  }

  Result<cv::Mat> read(size_t i) override {
    if (i >= t_us_.size()) return Status::InvalidArgument("frame " + std::to_string(i) + " is past the end");
    if (i != next_) {
      cap_->seek(i);
      next_ = i;
    }
    cv::Mat m;
    if (!cap_->read(&m)) return Status::BadInput(path_ + ": frame " + std::to_string(i) + " does not decode");
    ++next_;
    return m;
  }

 private:
  std::string path_;
  std::unique_ptr<media::VideoReader> cap_;
  size_t next_ = 0;
};

// ------------------------------------------------------------------ image folder
class ImageFolderSource final : public FrameSource {
 public:
  static Result<std::unique_ptr<FrameSource>> Open(const std::string& dir, const FrameOptions& o) {
    std::unique_ptr<ImageFolderSource> s(new ImageFolderSource());
    s->kind_ = "images";
    std::string ts = o.timestamps;
    if (ts.empty()) {
      for (const char* name : {"images.txt", "timestamps.txt", "times.txt"}) {
        if (fs::exists(fs::path(dir) / name)) {
          ts = (fs::path(dir) / name).string();
          break;
        }
      }
    }
    if (ts.empty())
      return Status::BadInput(dir + ": an image folder needs images.txt ('t path' lines) or timestamps.txt, "
                              "or --timestamps FILE");
    std::vector<std::string> paths;
    SACCADE_RETURN_IF_ERROR(ReadTimestampFile(ts, o.time_unit, &s->t_us_, &paths));
    const bool named = std::all_of(paths.begin(), paths.end(), [](const std::string& p) { return !p.empty(); });
    if (named) {
      for (const auto& p : paths) s->files_.push_back(fs::path(p).is_absolute() ? p : (fs::path(dir) / p).string());
    } else {
      std::vector<std::string> images;
      for (const auto& e : fs::directory_iterator(dir)) {
        const std::string ext = LowerExtension(e.path().string());
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" || ext == ".bmp")
          images.push_back(e.path().string());
      }
      std::sort(images.begin(), images.end());
      if (images.size() != s->t_us_.size())
        return Status::BadInput(dir + ": " + std::to_string(images.size()) + " images but " +
                                std::to_string(s->t_us_.size()) + " timestamps in " + ts);
      s->files_ = images;
    }
    auto first = s->read(0);
    if (!first.ok()) return first.status();
    s->width_ = first->cols;
    s->height_ = first->rows;
    return std::unique_ptr<FrameSource>(std::move(s));
  }

  Result<cv::Mat> read(size_t i) override {
    if (i >= files_.size()) return Status::InvalidArgument("frame " + std::to_string(i) + " is past the end");
    auto m = media::ReadImage(files_[i]);
    if (!m.ok() && m.status().code() == StatusCode::kUnsupported) return m.status();
    if (!m.ok()) return Status::BadInput(files_[i] + ": frame " + std::to_string(i) + " is missing or does not decode");
    return m;
  }

 private:
  std::vector<std::string> files_;
};

// ------------------------------------------------------------------ AEDAT4 frames
class Aedat4FrameSource final : public FrameSource {
 public:
  static Result<std::unique_ptr<FrameSource>> Open(const std::string& path) {
    std::unique_ptr<Aedat4FrameSource> s(new Aedat4FrameSource());
    s->kind_ = "aedat4";
    s->path_ = path;
    auto file = MappedFile::Open(path);
    if (!file.ok()) return file.status();
    s->file_ = *file;
    auto h = ParseAedat4Header(s->file_->data(), s->file_->size());
    if (!h.ok()) return h.status().WithContext(path);
    s->header_ = std::move(h).value();
    int frame_stream = -1;
    for (const auto& st : s->header_.streams) {
      if (st.type == "FRME" && frame_stream < 0) {
        frame_stream = st.id;
        s->width_ = st.size_x;
        s->height_ = st.size_y;
      }
    }
    if (frame_stream < 0) return Status::NotFound(path + ": the AEDAT4 file has no frame (FRME) stream");
    Status damage;
    for (const auto& p : ListAedat4Packets(s->file_->data(), s->file_->size(), s->header_, &damage)) {
      if (p.stream_id != frame_stream) continue;
      auto frame = s->decode(p);
      if (!frame.ok()) return frame.status();
      s->t_us_.push_back((*frame)->timestamp());
      s->packets_.push_back(p);
    }
    if (s->packets_.empty()) return Status::BadInput(path + ": the frame stream holds no frames");
    return std::unique_ptr<FrameSource>(std::move(s));
  }

  Result<cv::Mat> read(size_t i) override {
    if (i >= packets_.size()) return Status::InvalidArgument("frame " + std::to_string(i) + " is past the end");
    auto f = decode(packets_[i]);
    if (!f.ok()) return f.status();
    const aedat4::Frame* fr = *f;
    const int type = fr->format() == aedat4::FrameFormat_BGR ? CV_8UC3 : fr->format() == aedat4::FrameFormat_BGRA ? CV_8UC4 : CV_8UC1;
    const int w = fr->size_x(), h = fr->size_y();
    const size_t need = static_cast<size_t>(std::max(0, w)) * std::max(0, h) * CV_ELEM_SIZE(type);
    if (w <= 0 || h <= 0 || !fr->pixels() || fr->pixels()->size() < need)
      return Status::BadInput(path_ + ": frame " + std::to_string(i) + " has fewer pixels than its size says");
    return cv::Mat(h, w, type, const_cast<uint8_t*>(fr->pixels()->data())).clone();
  }

 private:
  Result<const aedat4::Frame*> decode(const Aedat4Packet& p) {
    SACCADE_RETURN_IF_ERROR(DecompressAedat4Packet(header_.compression, file_->data() + p.body_offset, p.body_bytes, &buf_)
                                .WithContext(path_ + ": byte " + std::to_string(p.header_offset)));
    flatbuffers::Verifier v(buf_.data(), buf_.size());
    if (!v.VerifySizePrefixedBuffer<aedat4::Frame>("FRME"))
      return Status::BadInput(path_ + ": byte " + std::to_string(p.header_offset) + ": not a valid Frame flatbuffer");
    return flatbuffers::GetSizePrefixedRoot<aedat4::Frame>(buf_.data());
  }

  std::string path_;
  std::shared_ptr<const MappedFile> file_;
  Aedat4Header header_;
  std::vector<Aedat4Packet> packets_;
  std::vector<uint8_t> buf_;
};

// ------------------------------------------------------------------ HDF5 frames
class Hdf5FrameSource final : public FrameSource {
 public:
  // libhdf5 crashes on some damaged files instead of failing (see
  // isolated_reader.h): the file is first opened, and its first and last frames
  // read, in a child process; only a file that passes is opened here.
  static Result<std::unique_ptr<FrameSource>> Open(const std::string& path, const FrameOptions& o) {
    SACCADE_RETURN_IF_ERROR(RunIsolated(
        [&]() -> Status {
          auto s = OpenHere(path, o);
          if (!s.ok()) return s.status();
          if ((*s)->size() == 0) return Status::Ok();
          SACCADE_RETURN_IF_ERROR((*s)->read(0).status());
          return (*s)->read((*s)->size() - 1).status();
        },
        path, "libhdf5"));
    return OpenHere(path, o);
  }

  static Result<std::unique_ptr<FrameSource>> OpenHere(const std::string& path, const FrameOptions& o) {
    h5::SilenceErrors();
    std::unique_ptr<Hdf5FrameSource> s(new Hdf5FrameSource());
    s->kind_ = "hdf5";
    s->path_ = path;
    s->file_ = h5::Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    if (!s->file_.valid()) return Status::BadInput(path + ": not a readable HDF5 file");
    // (images, times, time unit) of the known layouts.
    struct Layout {
      const char* images;
      const char* times;
      double to_us;
    };
    static const Layout kLayouts[] = {{"/frames/data", "/frames/t", 1.0},
                                      {"/ovc/left/data", "/ovc/ts", 1.0},
                                      {"/davis/left/image_raw", "/davis/left/image_raw_ts", 1e6}};
    std::string images = o.hdf5_dataset, times = o.hdf5_times;
    double to_us = 1.0;
    if (images.empty()) {
      for (const auto& l : kLayouts) {
        if (h5::Exists(s->file_.get(), l.images) && h5::Exists(s->file_.get(), l.times)) {
          images = l.images;
          times = l.times;
          to_us = l.to_us;
          break;
        }
      }
      if (images.empty())
        return Status::NotFound(path + ": no image dataset of a known layout (/frames/data, /ovc/left/data, "
                                "/davis/left/image_raw); name one with --hdf5-dataset and --hdf5-times");
    }
    if (!h5::Exists(s->file_.get(), images) || !h5::Exists(s->file_.get(), times))
      return Status::NotFound(path + ": dataset " + images + " or " + times + " does not exist");
    s->images_ = h5::Handle(H5Dopen2(s->file_.get(), images.c_str(), H5P_DEFAULT));
    const std::string missing = h5::MissingFilters(s->images_.get(), images);
    if (!missing.empty()) return Status::Unsupported(path + ": " + missing);
    const std::string short_images = h5::StorageMismatch(s->images_.get(), images);
    if (!short_images.empty()) return Status::BadInput(path + ": damaged HDF5: " + short_images);
    h5::Handle space(H5Dget_space(s->images_.get()));
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank != 3 && rank != 4) return Status::BadInput(path + ": " + images + " must be N x H x W or N x H x W x C");
    H5Sget_simple_extent_dims(space.get(), s->dims_, nullptr);
    // Declared sizes are checked before any frame is allocated from them.
    if (s->dims_[1] == 0 || s->dims_[2] == 0 || s->dims_[1] > kMaxSensorSide || s->dims_[2] > kMaxSensorSide ||
        (rank == 4 && (s->dims_[3] == 0 || s->dims_[3] > 4)))
      return Status::BadInput(path + ": " + images + " declares frames of " + std::to_string(s->dims_[2]) + "x" +
                              std::to_string(s->dims_[1]) + (rank == 4 ? "x" + std::to_string(s->dims_[3]) : "") +
                              "; at most " + std::to_string(kMaxSensorSide) + "x" + std::to_string(kMaxSensorSide) +
                              " with 1 to 4 channels are read");
    s->rank_ = rank;
    s->height_ = static_cast<int>(s->dims_[1]);
    s->width_ = static_cast<int>(s->dims_[2]);
    h5::Handle ts(H5Dopen2(s->file_.get(), times.c_str(), H5P_DEFAULT));
    const long long n = h5::Length(ts.get());
    if (n != static_cast<long long>(s->dims_[0]))
      return Status::BadInput(path + ": " + times + " has " + std::to_string(n) + " entries for " +
                              std::to_string(s->dims_[0]) + " images");
    if (h5::Elements(ts.get()) != n)  // one time per image: an N x K dataset would overrun `t`
      return Status::BadInput(path + ": " + times + " must be one-dimensional");
    const std::string short_storage = h5::StorageMismatch(ts.get(), times);
    if (!short_storage.empty()) return Status::BadInput(path + ": damaged HDF5: " + short_storage);
    std::vector<double> t(static_cast<size_t>(n));
    if (n > 0 && H5Dread(ts.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data()) < 0)
      return Status::BadInput(path + ": cannot read " + times);
    for (double v : t) s->t_us_.push_back(std::llround(v * to_us));
    for (size_t i = 1; i < s->t_us_.size(); ++i)
      if (s->t_us_[i] < s->t_us_[i - 1]) return Status::BadInput(path + ": " + times + " goes backwards at entry " + std::to_string(i));
    h5::Handle type(H5Dget_type(s->images_.get()));
    s->depth_ = H5Tget_class(type.get()) == H5T_FLOAT ? CV_32F : H5Tget_size(type.get()) == 2 ? CV_16U : CV_8U;
    return std::unique_ptr<FrameSource>(std::move(s));
  }

  Result<cv::Mat> read(size_t i) override {
    if (i >= t_us_.size()) return Status::InvalidArgument("frame " + std::to_string(i) + " is past the end");
    const int channels = rank_ == 4 ? static_cast<int>(dims_[3]) : 1;
    cv::Mat m(height_, width_, CV_MAKETYPE(depth_, channels));
    hsize_t start[4] = {i, 0, 0, 0}, count[4] = {1, dims_[1], dims_[2], rank_ == 4 ? dims_[3] : 1};
    h5::Handle fspace(H5Dget_space(images_.get()));
    H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    h5::Handle mspace(H5Screate_simple(rank_, count, nullptr));
    const hid_t mt = depth_ == CV_32F ? H5T_NATIVE_FLOAT : depth_ == CV_16U ? H5T_NATIVE_UINT16 : H5T_NATIVE_UINT8;
    if (H5Dread(images_.get(), mt, mspace.get(), fspace.get(), H5P_DEFAULT, m.data) < 0)
      return Status::BadInput(path_ + ": frame " + std::to_string(i) + " cannot be read");
    return m;
  }

 private:
  std::string path_;
  h5::Handle file_, images_;
  hsize_t dims_[4] = {0, 0, 0, 0};
  int rank_ = 3;
  int depth_ = CV_8U;
};

}  // namespace

Result<std::unique_ptr<FrameSource>> OpenFrames(const std::string& path, const FrameOptions& o) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Status::NotFound(path + ": no such file or folder");
  if (S_ISDIR(st.st_mode)) return ImageFolderSource::Open(path, o);
  std::ifstream f(path, std::ios::binary);
  char head[16] = {};
  f.read(head, sizeof(head));
  if (std::memcmp(head, kAedat4Magic, kAedat4MagicBytes) == 0) return Aedat4FrameSource::Open(path);
  if (std::memcmp(head, "\x89HDF\r\n\x1a\n", 8) == 0) return Hdf5FrameSource::Open(path, o);
  return VideoSource::Open(path, o);
}

cv::Mat Grey8(const cv::Mat& frame) {
  cv::Mat g;
  if (frame.channels() == 3) cv::cvtColor(frame, g, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4) cv::cvtColor(frame, g, cv::COLOR_BGRA2GRAY);
  else g = frame;
  if (g.depth() != CV_8U) g.convertTo(g, CV_8U, g.depth() == CV_16U ? 1.0 / 257 : 1.0);
  return g;
}

}  // namespace saccade::io
