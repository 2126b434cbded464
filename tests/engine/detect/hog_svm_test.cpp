#include "engine/detect/hog_svm.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "tests/support/test_data.h"

namespace saccade::detect {
namespace {

// A frame of noisy grey background with figures of two classes: "post" (a tall
// bright bar with a round head) and "cart" (a wide dark body on two wheels),
// at random places and sizes that do not overlap.
LabelledFrame Scene(std::mt19937& rng, int n_post, int n_cart) {
  std::uniform_real_distribution<double> u(0, 1);
  LabelledFrame f;
  f.bgr = cv::Mat(240, 320, CV_8UC3);
  cv::randn(f.bgr, cv::Scalar::all(110), cv::Scalar::all(18));
  cv::GaussianBlur(f.bgr, f.bgr, cv::Size(5, 5), 1.5);
  for (int i = 0; i < n_post + n_cart; ++i) {
    const bool post = i < n_post;
    for (int tries = 0; tries < 50; ++tries) {
      const double h = post ? 50 + 30 * u(rng) : 28 + 16 * u(rng);
      const double w = post ? h * 0.4 : h * 2.2;
      const cv::Rect2d b(5 + u(rng) * (310 - w), 5 + u(rng) * (230 - h), w, h);
      bool free = true;
      for (const auto& o : f.boxes) free = free && (o & cv::Rect2d(b.x - 8, b.y - 8, b.width + 16, b.height + 16)).area() == 0;
      if (!free) continue;
      if (post) {
        const double r = w / 2;
        cv::circle(f.bgr, cv::Point2d(b.x + r, b.y + r), static_cast<int>(r), cv::Scalar::all(235), cv::FILLED, cv::LINE_AA);
        cv::rectangle(f.bgr, cv::Rect2d(b.x + w * 0.15, b.y + 2 * r, w * 0.7, h - 2 * r), cv::Scalar::all(220), cv::FILLED);
      } else {
        const double wr = h * 0.22;
        cv::rectangle(f.bgr, cv::Rect2d(b.x, b.y, w, h - wr), cv::Scalar::all(30), cv::FILLED);
        for (double cx : {b.x + w * 0.22, b.x + w * 0.78})
          cv::circle(f.bgr, cv::Point2d(cx, b.y + h - wr), static_cast<int>(wr), cv::Scalar::all(250), cv::FILLED, cv::LINE_AA);
      }
      f.boxes.push_back(b);
      f.labels.push_back(post ? "post" : "cart");
      break;
    }
  }
  return f;
}

double Iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double i = (a & b).area();
  return i / (a.area() + b.area() - i);
}

class HogSvmTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::mt19937 rng(7);
    std::vector<LabelledFrame> train;
    for (int i = 0; i < 16; ++i) train.push_back(Scene(rng, 2, 2));
    HogSvmTrainOptions o;
    o.window_long_side = 64;
    auto m = TrainHogSvm(train, o);
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    model_ = new HogSvmModel(std::move(m).value());
  }
  static void TearDownTestSuite() { delete model_; }
  static HogSvmModel* model_;
};
HogSvmModel* HogSvmTest::model_ = nullptr;

TEST_F(HogSvmTest, WindowsFollowEachClassShape) {
  ASSERT_EQ(model_->classes.size(), 2u);
  // Labels in sorted order; the cart (aspect 2.2) is wide, the post (0.4) tall.
  EXPECT_EQ(model_->classes[0].label, "cart");
  EXPECT_EQ(model_->classes[0].window, cv::Size(64, 32));
  EXPECT_EQ(model_->classes[1].label, "post");
  EXPECT_EQ(model_->classes[1].window, cv::Size(24, 64));
}

TEST_F(HogSvmTest, ClassifiesAndDetectsFiguresOfUnseenFrames) {
  auto det = MakeHogSvmDetector(*model_);
  ASSERT_TRUE(det->can_classify());
  std::mt19937 rng(99);  // frames the model has not seen
  int boxes = 0, right = 0, background = 0;
  std::vector<std::pair<double, bool>> scored;  // every detection: score, matches a figure of its class
  for (int i = 0; i < 6; ++i) {
    const LabelledFrame f = Scene(rng, 2, 2);
    for (size_t k = 0; k < f.boxes.size(); ++k) {
      auto c = det->Classify(f.bgr, f.boxes[k]);
      ASSERT_TRUE(c.ok());
      ++boxes;
      right += c->has_value() && (*c)->label == f.labels[k];
    }
    // A blank window (beyond the frame: its edge repeated) is neither class.
    auto bg = det->Classify(f.bgr, cv::Rect2d(-40, -40, 30, 30));
    ASSERT_TRUE(bg.ok());
    EXPECT_FALSE(bg->has_value()) << (*bg)->label;
    auto d = det->Detect(f.bgr);
    ASSERT_TRUE(d.ok());
    for (const ImageDetection& x : *d) {
      bool match = false;
      double overlap = 0;
      for (size_t k = 0; k < f.boxes.size(); ++k) {
        match = match || (f.labels[k] == x.label && Iou(f.boxes[k], x.box) > 0.5);
        overlap = std::max(overlap, Iou(f.boxes[k], x.box));
      }
      scored.emplace_back(x.score, match);
      background += overlap < 0.1;
      EXPECT_GT(x.score, 0.5);  // a positive margin
    }
  }
  EXPECT_EQ(right, boxes);
  // Ranked by score, as AP ranks them: nearly all of the best `boxes` detections
  // are figures; the rest are low-margin boxes shifted off a figure, never background.
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  int top_right = 0;
  for (size_t i = 0; i < scored.size() && i < static_cast<size_t>(boxes); ++i) top_right += scored[i].second;
  EXPECT_GE(top_right, boxes * 9 / 10) << top_right << " of the best " << boxes << " detections";
  EXPECT_EQ(background, 0);
}

TEST_F(HogSvmTest, ModelRoundTripsAndBadFilesAreRefusedWithTheirFault) {
  const std::string dir = test::ScratchDir("hog_svm");
  ASSERT_TRUE(SaveHogSvm(dir + "/m.json", *model_).ok());
  auto back = LoadHogSvm(dir + "/m.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->classes.size(), model_->classes.size());
  for (size_t k = 0; k < back->classes.size(); ++k) {
    EXPECT_EQ(back->classes[k].label, model_->classes[k].label);
    EXPECT_EQ(back->classes[k].window, model_->classes[k].window);
    EXPECT_EQ(back->classes[k].weights, model_->classes[k].weights);
    EXPECT_EQ(back->classes[k].bias, model_->classes[k].bias);
  }
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  auto wrong = LoadHogSvm(write("w.json", R"({"format": "other"})"));
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("not a Saccade HOG-SVM model"), std::string::npos);
  const std::string head = R"({"format": "saccade-hog-svm", "version": 1, "margin": 0.125, "classes": [)";
  auto few = LoadHogSvm(write("f.json", head + R"({"label": "car", "window": [48, 24], "bias": 0.5, "weights": [1, 2]}]})"));
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.status().message().find("classes[0] (car): needs 360 weights for its window, has 2"), std::string::npos)
      << few.status().ToString();
  auto odd = LoadHogSvm(write("o.json", head + R"({"label": "car", "window": [50, 24], "bias": 0.5, "weights": []}]})"));
  ASSERT_FALSE(odd.ok());
  EXPECT_NE(odd.status().message().find("multiples of 8"), std::string::npos);
  // A number beyond the float range is refused, not cast (that would be undefined).
  auto huge = LoadHogSvm(write("h.json", head + R"({"label": "car", "window": [48, 24], "bias": 1e300, "weights": []}]})"));
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.status().message().find("bias must be a finite number"), std::string::npos) << huge.status().ToString();
  auto garbage = LoadHogSvm(write("g.json", "\x01\x02{{{ not json"));
  EXPECT_FALSE(garbage.ok());
  EXPECT_FALSE(LoadHogSvm(dir + "/missing.json").ok());
}

TEST(HogSvm, TrainingWithoutExamplesIsAClearError) {
  LabelledFrame f;
  f.bgr = cv::Mat(100, 100, CV_8UC3, cv::Scalar::all(0));
  f.boxes = {cv::Rect2d(10, 10, 5, 5)};
  f.labels = {"tiny"};
  auto m = TrainHogSvm({f, f});
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("no class has two GT boxes of at least 12 px"), std::string::npos) << m.status().ToString();
}

}  // namespace
}  // namespace saccade::detect
