// Paper 001's comparison on RGB frames (its Tables 5 and 6): an image detector
// on the downscaled full frame ("FF"), on crops of the frame around the event
// region proposals carried through the rig ("Crop"), and the proposals
// themselves labelled by the detector's best answer in their crop ("EPCNet":
// the event camera as region proposer, the detector as classifier).
#pragma once

#include <optional>
#include <vector>

#include "engine/core/progress.h"
#include "engine/detect/box_transfer.h"
#include "engine/detect/image_detector.h"
#include "engine/detect/proposals.h"
#include "engine/io/boxes.h"
#include "engine/io/frames.h"
#include "engine/core/rig.h"

namespace saccade::detect {

struct EpcnetOptions {
  BoxTransfer transfer;       // plane depth of the proposals in the RGB camera
  double crop_padding_px = 100;  // paper 001's pixel error added to each crop
  int full_frame_side = 640;     // the detector's input limit for FF
  // Frame timestamp + this = event clock; unset: the rig's rgb_time_offset_us
  // (a session's "frames" offset adds to it: FramesShiftUs).
  std::optional<int64_t> frames_shift_us;
};

struct EpcnetResult {
  std::vector<int64_t> frame_t_us;    // RGB frame times on the event clock, one per window
  std::vector<io::Box> full_frame, crop, epcnet;  // camera "rgb", t_us = the frame's time
  // Detector time per frame. EPCNet's is the classifier's on the proposal boxes
  // when the detector can classify (HOG-SVM), otherwise the crops' (its labels
  // come from the detections in the crops).
  std::vector<double> full_frame_ms, crop_ms, epcnet_ms;
};

// For each window, the RGB frame nearest its end. `proposal_classifier`, when
// given, labels the proposals instead of `detector` (paper 001 pairs a detector
// for FF and Crop with a classifier for the proposals).
Result<EpcnetResult> RunEpcnet(const std::vector<WindowProposals>& windows, io::FrameSource& frames, const Rig& rig,
                               ImageDetector& detector, const EpcnetOptions& options, const Progress& progress = Progress(),
                               ImageDetector* proposal_classifier = nullptr);

}  // namespace saccade::detect
