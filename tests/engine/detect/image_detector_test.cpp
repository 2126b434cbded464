// RGB-image detectors: the ONNX path with a tiny model written by the test
// (its output rows are the input's pixels, so the decoding has exact answers),
// the HOG detector's contract, and the crop / downscale mappings.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>

#include "engine/detect/epcnet.h"
#include "engine/detect/image_detector.h"
#include "tests/support/test_data.h"

namespace saccade::detect {
namespace {

// Protocol-buffer wire format, enough for an ONNX ModelProto.
struct Pb {
  std::string b;
  void varint(uint64_t v) {
    while (v >= 0x80) b += static_cast<char>((v & 0x7f) | 0x80), v >>= 7;
    b += static_cast<char>(v);
  }
  Pb& num(int field, uint64_t v) { varint(static_cast<uint64_t>(field) << 3), varint(v); return *this; }
  Pb& bytes(int field, const std::string& s) { varint((static_cast<uint64_t>(field) << 3) | 2), varint(s.size()), b += s; return *this; }
  Pb& msg(int field, const Pb& m) { return bytes(field, m.b); }
};

Pb TensorType(const std::vector<int64_t>& dims) {
  Pb shape;
  for (int64_t d : dims) shape.msg(1, Pb().num(1, static_cast<uint64_t>(d)));  // Dimension.dim_value
  Pb tensor;
  tensor.num(1, 1).msg(2, shape);  // elem_type FLOAT, shape
  return Pb().msg(1, tensor);      // TypeProto.tensor_type
}

// images [1, 3, 4, 4] -> Flatten(axis 1) -> Reshape to [1, 8, 6] -> rows.
std::string TinyModel() {
  Pb flatten;
  flatten.bytes(1, "images").bytes(2, "flat").bytes(3, "flatten").bytes(4, "Flatten");
  flatten.msg(5, Pb().bytes(1, "axis").num(3, 1).num(20, 2));  // AttributeProto: name, i, type INT
  Pb reshape;
  reshape.bytes(1, "flat").bytes(1, "shape").bytes(2, "rows").bytes(3, "reshape").bytes(4, "Reshape");
  Pb shape;  // TensorProto: dims [3], INT64, int64_data
  shape.num(1, 3).num(2, 7).bytes(8, "shape");
  for (int64_t v : {1, 8, 6}) shape.num(7, static_cast<uint64_t>(v));
  Pb graph;
  graph.msg(1, flatten).msg(1, reshape).bytes(2, "tiny").msg(5, shape);
  graph.msg(11, Pb().bytes(1, "images").msg(2, TensorType({1, 3, 4, 4})));
  graph.msg(12, Pb().bytes(1, "rows").msg(2, TensorType({1, 8, 6})));
  Pb model;
  model.num(1, 7).msg(8, Pb().bytes(1, "").num(2, 13)).bytes(2, "saccade-test").msg(7, graph);
  return model.b;
}

TEST(ImageDetectorTest, OnnxModelLoadsRunsAndDecodes) {
  const std::string path = test::ScratchDir("onnx") + "/tiny.onnx";
  std::ofstream(path, std::ios::binary) << TinyModel();
  OnnxDetectorOptions o;
  o.input_size = 4;
  o.input_scale = 1.0;  // rows carry the pixel values as they are
  o.swap_rb = false;
  o.score_threshold = 0.5f;
  o.labels = {"person"};
  auto det = MakeOnnxDetector(path, o);
  ASSERT_TRUE(det.ok()) << det.status().message();
  // The blob is channel-major: rows 0-1 come from channel 0 (blue), 2-4 from green...
  // Channel 0's first six values are row 0: (cx 2, cy 2, w 2, h 2, objectness 1, class 1).
  cv::Mat img(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  const int row0[6] = {2, 2, 2, 2, 1, 1};
  for (int k = 0; k < 6; ++k) img.at<cv::Vec3b>(k / 4, k % 4)[0] = static_cast<uint8_t>(row0[k]);
  auto found = (*det)->Detect(img);
  ASSERT_TRUE(found.ok()) << found.status().message();
  ASSERT_EQ(found->size(), 1u);
  EXPECT_EQ((*found)[0].label, "person");
  EXPECT_DOUBLE_EQ((*found)[0].score, 1.0);
  EXPECT_DOUBLE_EQ((*found)[0].box.x, 1.0);
  EXPECT_DOUBLE_EQ((*found)[0].box.width, 2.0);
  // Not a model: a message, not a crash.
  const std::string bad = test::ScratchDir("onnx") + "/bad.onnx";
  std::ofstream(bad) << "not a model";
  EXPECT_FALSE(MakeOnnxDetector(bad, o).ok());
  EXPECT_EQ(MakeOnnxDetector(path + ".missing", o).status().code(), StatusCode::kNotFound);
}

TEST(ImageDetectorTest, YoloRowsAreUnletterboxedAndSuppressed) {
  // Two overlapping boxes of class 1 and one of class 0, in a 640 input for a
  // 1280x720 frame (scale 0.5, 140 px bars above and below).
  cv::Mat rows = (cv::Mat_<float>(4, 7) << 320, 320, 100, 50, 0.9f, 0.1f, 0.9f,   //
                                           322, 321, 100, 50, 0.8f, 0.1f, 0.9f,   // overlaps the first
                                           100, 200, 40, 80, 0.9f, 0.9f, 0.1f,    //
                                           500, 500, 10, 10, 0.1f, 0.9f, 0.9f);   // below the threshold
  OnnxDetectorOptions o;
  o.labels = {"person", "car"};
  const auto d = DecodeYoloRows(rows, 0.5, cv::Point2d(0, 140), o);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].label, "person");  // 0.81 ranks first
  EXPECT_NEAR(d[0].box.x, (100 - 20) / 0.5, 1e-9);
  EXPECT_NEAR(d[0].box.y, (200 - 40 - 140) / 0.5, 1e-9);
  EXPECT_EQ(d[1].label, "car");
  EXPECT_NEAR(d[1].box.width, 200, 1e-9);
}

class FixedDetector final : public ImageDetector {
 public:
  std::string name() const override { return "fixed"; }
  Result<std::vector<ImageDetection>> Detect(const cv::Mat& bgr) override {
    seen.push_back(bgr.size());
    return std::vector<ImageDetection>{{cv::Rect2d(bgr.cols / 4.0, bgr.rows / 4.0, bgr.cols / 2.0, bgr.rows / 2.0), "x", 0.5}};
  }
  std::vector<cv::Size> seen;
};

TEST(ImageDetectorTest, CropsAndDownscalingMapBackToFramePixels) {
  const cv::Mat frame(720, 1280, CV_8UC3, cv::Scalar::all(90));
  FixedDetector det;
  auto crops = DetectInCrops(det, frame, {cv::Rect2d(100, 100, 200, 100), cv::Rect2d(1200, 650, 200, 200)});
  ASSERT_TRUE(crops.ok());
  ASSERT_EQ(crops->size(), 2u);
  EXPECT_EQ((*crops)[0].box, cv::Rect2d(150, 125, 100, 50));
  EXPECT_EQ(det.seen[1], cv::Size(80, 70));  // the second crop clipped to the frame
  auto small = DetectDownscaled(det, frame, 640);
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(det.seen[2], cv::Size(640, 360));
  EXPECT_NEAR((*small)[0].box.x, 320, 1e-9);
  EXPECT_NEAR((*small)[0].box.width, 640, 1e-9);
}

// Frames held in memory, for RunEpcnet.
class MemoryFrames final : public io::FrameSource {
 public:
  MemoryFrames(std::vector<int64_t> t, cv::Size size) {
    t_us_ = std::move(t);
    width_ = size.width, height_ = size.height;
    kind_ = "memory";
  }
  Result<cv::Mat> read(size_t) override { return cv::Mat(height_, width_, CV_8UC3, cv::Scalar::all(60)); }
};

TEST(ImageDetectorTest, EpcnetRunsFullFrameCropAndProposalVariants) {
  Rig rig;
  rig.event_camera = CameraModel(640, 480, 500.0, 500.0, 319.5, 239.5);
  rig.rgb_camera = CameraModel(1280, 960, 1000.0, 1000.0, 639.5, 479.5);  // twice the event camera, same view
  MemoryFrames frames({0, 33333, 66666}, cv::Size(1280, 960));
  WindowProposals w;
  w.t_us = 33000;
  w.boxes.push_back({0, 100, 100, 139, 179, 500, 800});  // 40 x 80 event pixels
  FixedDetector det;
  EpcnetOptions o;
  o.transfer.at_infinity = true;
  o.crop_padding_px = 50;
  auto r = RunEpcnet({w}, frames, rig, det, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->frame_t_us, std::vector<int64_t>{33333});  // the frame nearest the window's end
  // FF: the frame at 640 px wide, the detector's centred half box scaled back.
  ASSERT_EQ(r->full_frame.size(), 1u);
  EXPECT_NEAR(r->full_frame[0].x, 320, 1e-9);
  EXPECT_EQ(r->full_frame[0].camera, "rgb");
  // The proposal in the RGB camera: (100..140) x 2 about the principal points, then padded by 50.
  const double px = 639.5 + (100 - 0.5 - 319.5) * 2;  // the box's left edge, as TransferBox samples it
  ASSERT_EQ(r->crop.size(), 1u);
  ASSERT_EQ(r->epcnet.size(), 1u);
  EXPECT_NEAR(r->epcnet[0].x, px + 1, 1.5);
  EXPECT_NEAR(r->epcnet[0].w, 80, 2.5);
  EXPECT_EQ(r->epcnet[0].label, "x");
  EXPECT_NEAR(r->crop[0].x, (px + 1 - 50) + (r->epcnet[0].w + 100) / 4, 2.5);  // the crop's centred half box
  EXPECT_EQ(r->full_frame_ms.size(), 1u);
  // Frames stamped 30 ms late on their own clock (a session's frames offset of
  // -30 ms): the window's frame is the one stamped 66.7 ms, on the event clock at
  // 36.7 ms, where its boxes are put.
  o.frames_shift_us = -30000;
  r = RunEpcnet({w}, frames, rig, det, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->frame_t_us, std::vector<int64_t>{36666});
  ASSERT_EQ(r->epcnet.size(), 1u);
  EXPECT_EQ(r->epcnet[0].t_us, 36666);
  // Unset, the rig's offset applies.
  o.frames_shift_us.reset();
  rig.rgb_time_offset_us = -30000;
  r = RunEpcnet({w}, frames, rig, det, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->frame_t_us, std::vector<int64_t>{36666});
}

TEST(ImageDetectorTest, HogFindsNoOneInAPlainImageAndSkipsTinyOnes) {
  auto hog = MakeHogPeopleDetector();
  EXPECT_EQ(hog->name(), "hog-people");
  auto none = hog->Detect(cv::Mat(256, 192, CV_8UC3, cv::Scalar::all(128)));
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  auto tiny = hog->Detect(cv::Mat(20, 20, CV_8UC3, cv::Scalar::all(128)));  // smaller than its 64x128 window
  ASSERT_TRUE(tiny.ok());
  EXPECT_TRUE(tiny->empty());
}

}  // namespace
}  // namespace saccade::detect
