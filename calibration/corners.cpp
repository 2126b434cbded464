#include "calibration/corners.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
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

namespace {

}  // namespace

CornerView DetectCorners(const cv::Mat& image, const CheckerboardOptions& board, Detector detector,
                         const std::string& name) {
  CornerView v;
  v.name = name;
  v.image_size = image.size();
  const cv::Mat grey = io::Grey8(image);
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  std::vector<cv::Point2f> corners;
  if (detector != Detector::kClassic) {
    for (int flags : {cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY, 0}) {
      if (cv::findChessboardCornersSB(grey, pattern, corners, flags)) {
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
    const cv::Mat img = cv::imread(p, cv::IMREAD_GRAYSCALE);
    if (img.empty()) return Status::InvalidArgument("cannot read the image " + p);
    out.push_back(DetectCorners(img, board, detector, std::filesystem::path(p).filename().string()));
  }
  return out;
}

}  // namespace saccade::calib
