#include "calibration/corners.h"
#include "engine/core/media.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/io/frames.h"

namespace saccade::calib {

const char* DetectorName(Detector d) {
  switch (d) {
    case Detector::kSectorBased: return "sb";
    case Detector::kClassic: return "classic";
    case Detector::kAuto: return "auto";
  }
  return "?";
}

std::optional<Detector> ParseDetector(const std::string& name) {
  for (Detector d : {Detector::kSectorBased, Detector::kClassic, Detector::kAuto})
    if (name == DetectorName(d)) return d;
  return std::nullopt;
}

double SmallestCornerSpacing(const std::vector<cv::Point2f>& c, const cv::Size& pattern) {
  double spacing = 1e9;
  for (int r = 0; r < pattern.height; ++r)
    for (int k = 0; k < pattern.width; ++k) {
      const size_t i = static_cast<size_t>(r * pattern.width + k);
      if (i >= c.size()) return spacing;
      if (k + 1 < pattern.width && i + 1 < c.size())
        spacing = std::min(spacing, static_cast<double>(cv::norm(c[i + 1] - c[i])));
      if (r + 1 < pattern.height && i + static_cast<size_t>(pattern.width) < c.size())
        spacing = std::min(spacing, static_cast<double>(cv::norm(c[i + static_cast<size_t>(pattern.width)] - c[i])));
    }
  return spacing;
}

namespace {

// cornerSubPix's half window for a board: about a third of the smallest spacing
// of neighbouring corners (the window must stay inside the squares around a
// corner), within 2..11 px.
int SubPixHalfWindow(const std::vector<cv::Point2f>& c, const cv::Size& pattern) {
  return std::clamp(static_cast<int>(SmallestCornerSpacing(c, pattern) / 3), 2, 11);
}

}  // namespace

CornerView DetectCorners(const cv::Mat& image, const CheckerboardOptions& board, Detector detector,
                         const std::string& name, CornerRefinement refinement) {
  CornerView v;
  v.name = name;
  v.image_size = image.size();
  const cv::Mat grey = io::Grey8(image);
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  std::vector<cv::Point2f> corners;
  if (detector != Detector::kClassic) {
    // The sector-based detector locates the corners; on camera images cornerSubPix
    // refines them. Against the simulator's true corners this beat the detector's
    // own CALIB_CB_ACCURACY refinement (0.055 against 0.104 px RMS over six 1440x1080
    // RGB views of calibration-rig) at a quarter of its time (0.45 against 1.9 s).
    const bool subpix = refinement == CornerRefinement::kSubPix;
    const int first = cv::CALIB_CB_NORMALIZE_IMAGE | (subpix ? 0 : cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
    // A large image is searched at half its size, which only has to locate the
    // corners for cornerSubPix (on six 1440x1080 views of calibration-rig: the same
    // corners to 1e-4 px, 0.12 instead of 0.48 s).
    bool located = false;
    if (subpix && grey.total() >= 1000000) {
      cv::Mat half;
      cv::resize(grey, half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
      if (cv::findChessboardCornersSB(half, pattern, corners, cv::CALIB_CB_NORMALIZE_IMAGE)) {
        for (auto& p : corners) p = p * 2.f + cv::Point2f(0.5f, 0.5f);
        located = true;
      }
    }
    for (int flags : {first, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE, 0}) {
      if (located || cv::findChessboardCornersSB(grey, pattern, corners, flags)) {
        if (subpix) {
          const int w = SubPixHalfWindow(corners, pattern);
          cv::cornerSubPix(grey, corners, cv::Size(w, w), cv::Size(-1, -1),
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 0.001));
        }
        v.found = true;
        v.detector = "sb";
        break;
      }
    }
  }
  if (!v.found && detector != Detector::kSectorBased) {
    if (cv::findChessboardCorners(grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      cv::cornerSubPix(grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
      v.found = true;
      v.detector = "classic";
    }
  }
  if (!v.found) return v;
  v.corners = std::move(corners);
  const cv::Scalar sharp = cv::estimateChessboardSharpness(grey, pattern, v.corners);
  v.sharpness_px = sharp[0];
  return v;
}

Result<std::vector<CornerView>> DetectCornersInFiles(const std::vector<std::string>& paths,
                                                     const CheckerboardOptions& board, Detector detector) {
  std::vector<CornerView> out;
  for (const auto& p : paths) {
    auto img = media::ReadImage(p, media::ImageMode::kGray);
    if (!img.ok()) return Status::InvalidArgument("cannot read the image " + p + ": " + img.status().message());
    out.push_back(DetectCorners(*img, board, detector, std::filesystem::path(p).filename().string()));
  }
  return out;
}

}  // namespace saccade::calib
