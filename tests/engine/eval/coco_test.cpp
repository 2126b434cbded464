// COCO evaluation against cases computed by hand from pycocotools' algorithm.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "engine/eval/coco.h"
#include "engine/eval/coco_boxes.h"
#include "engine/eval/coco_json.h"
#include "tests/support/test_data.h"

namespace saccade::eval {
namespace {

constexpr double kOne = 1.0 / (1.0 + 2.220446049250313e-16);  // tp / (tp + fp + eps) for one TP

struct Builder {
  CocoData d;
  explicit Builder(int images = 1, int cats = 1) {
    for (int i = 1; i <= images; ++i) d.image_ids.push_back(i);
    for (int c = 1; c <= cats; ++c) d.category_ids.push_back(c), d.category_names.push_back("c" + std::to_string(c));
  }
  Builder& Gt(int64_t id, CocoBox b, int64_t img = 1, int64_t cat = 1, bool crowd = false, double area = -1) {
    d.gt.push_back({id, img, cat, b, area < 0 ? b.w * b.h : area, crowd});
    return *this;
  }
  Builder& Dt(CocoBox b, double score, int64_t img = 1, int64_t cat = 1) {
    d.dt.push_back({img, cat, b, score});
    return *this;
  }
  CocoEvaluation Eval(CocoParams p = {}) const {
    auto r = EvaluateCoco(d, p);
    EXPECT_TRUE(r.ok()) << r.status().message();
    return *r;
  }
};

TEST(CocoTest, LinspaceReproducesTheThresholdsPycocotoolsLooksUp) {
  const auto t = NumpyLinspace(0.5, 0.95, 10);
  ASSERT_EQ(t.size(), 10u);
  EXPECT_EQ(t[0], 0.5);
  EXPECT_EQ(t[5], 0.75);  // summarize() finds AP75 by float equality
  EXPECT_EQ(t[9], 0.95);
  const auto r = NumpyLinspace(0.0, 1.0, 101);
  EXPECT_EQ(r[1], 0.01);
  EXPECT_EQ(r[100], 1.0);
  auto parsed = ParseIouThresholds("0.5:0.05:0.95");
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(*parsed, t);
  parsed = ParseIouThresholds("0.1,0.25,0.4");
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(*parsed, (std::vector<double>{0.1, 0.25, 0.4}));
  EXPECT_FALSE(ParseIouThresholds("0.5:x:0.9").ok());
  EXPECT_FALSE(ParseIouThresholds("1.5").ok());
}

TEST(CocoTest, NumpySumIsPairwise) {
  // Eight accumulators joined as ((r0+r1)+(r2+r3))+((r4+r5)+(r6+r7)): the ones
  // survive next to 1e16 only if they are added to each other first.
  const double eight[8] = {1e16, 1.0, 1.0, 1.0, -1e16, 0, 0, 0};
  EXPECT_EQ(NumpySum(eight, 8), 2.0);
  double naive = 0;
  for (double x : eight) naive += x;
  EXPECT_EQ(naive, 0.0);
  // Fewer than eight: a plain running sum.
  EXPECT_EQ(NumpySum(eight, 4), 1e16);
  // More than 128: the halves are summed separately.
  std::vector<double> v(256, 0.0);
  v[0] = 1e16, v[1] = 1.0, v[128] = 1.0, v[129] = -1e16;
  EXPECT_EQ(NumpySum(v.data(), v.size()), 0.0);  // (1e16 + 1) + (1 - 1e16): each half rounds
  v[2] = 1.0, v[3] = 1.0;
  EXPECT_EQ(NumpySum(v.data(), v.size()), 2.0);  // r2 + r3 = 2 is exact next to 1e16
}

TEST(CocoTest, PerfectMatchGivesOneMinusEpsilon) {
  const auto ev = Builder().Gt(1, {10, 10, 100, 100}).Dt({10, 10, 100, 100}, 0.9).Eval();
  EXPECT_EQ(ev.stats[0], kOne);  // 0.9999999999999998, as pycocotools prints it
  EXPECT_LT(ev.stats[0], 1.0);
  // AP50 averages 101 values of kOne, and numpy's pairwise sum of them over 101
  // rounds to the double just below 1 (0.9999999999999999).
  EXPECT_EQ(ev.stats[1], std::nextafter(1.0, 0.0));
  EXPECT_EQ(ev.stats[2], std::nextafter(1.0, 0.0));
  EXPECT_EQ(ev.stats[3], -1);  // no small GT
  EXPECT_EQ(ev.stats[4], -1);
  EXPECT_EQ(ev.stats[5], kOne);
  EXPECT_EQ(ev.stats[6], 1.0);  // recall is tp / npig exactly
  EXPECT_EQ(ev.stats[8], 1.0);
  ASSERT_EQ(ev.summary_lines.size(), 12u);
  EXPECT_EQ(ev.summary_lines[0], " Average Precision  (AP) @[ IoU=0.50:0.95 | area=   all | maxDets=100 ] = 1.000");
  EXPECT_EQ(ev.summary_lines[1], " Average Precision  (AP) @[ IoU=0.50      | area=   all | maxDets=100 ] = 1.000");
  EXPECT_EQ(ev.summary_lines[3], " Average Precision  (AP) @[ IoU=0.50:0.95 | area= small | maxDets=100 ] = -1.000");
  EXPECT_EQ(ev.summary_lines[6], " Average Recall     (AR) @[ IoU=0.50:0.95 | area=   all | maxDets=  1 ] = 1.000");
  EXPECT_EQ(ev.summary_lines[10], " Average Recall     (AR) @[ IoU=0.50:0.95 | area=medium | maxDets=100 ] = -1.000");
}

TEST(CocoTest, GroundTruthIdZeroNeverMatches) {
  const auto ev = Builder().Gt(0, {10, 10, 100, 100}).Dt({10, 10, 100, 100}, 0.9).Eval();
  EXPECT_EQ(ev.stats[0], 0.0);
  EXPECT_EQ(ev.stats[8], 0.0);
}

TEST(CocoTest, AllMissesGiveZero) {
  const auto ev = Builder().Gt(1, {0, 0, 50, 50}).Gt(2, {200, 200, 50, 50}).Dt({100, 0, 50, 50}, 0.9).Dt({0, 100, 50, 50}, 0.8).Eval();
  EXPECT_EQ(ev.stats[0], 0.0);
  EXPECT_EQ(ev.stats[1], 0.0);
  EXPECT_EQ(ev.stats[8], 0.0);
  // No detections at all: recall 0 and precision 0, not "undefined".
  const auto none = Builder().Gt(1, {0, 0, 50, 50}).Eval();
  EXPECT_EQ(none.stats[0], 0.0);
  EXPECT_EQ(none.stats[8], 0.0);
}

TEST(CocoTest, DetectionsInACrowdRegionAreIgnoredNotFalse) {
  // The higher-scored detection lies inside the crowd box: IoU with a crowd is
  // intersection / detection area = 1, so it is matched to an ignored GT and ignored.
  Builder b;
  b.Gt(1, {0, 0, 100, 100}).Gt(2, {200, 0, 300, 300}, 1, 1, /*crowd=*/true);
  b.Dt({220, 20, 40, 40}, 0.95).Dt({230, 30, 40, 40}, 0.93).Dt({0, 0, 100, 100}, 0.9);
  const auto ev = b.Eval();
  EXPECT_EQ(ev.stats[0], kOne);
  EXPECT_EQ(ev.stats[8], 1.0);
  EXPECT_DOUBLE_EQ(BoxIou({220, 20, 40, 40}, {200, 0, 300, 300}, true), 1.0);
  // The same box as a regular GT: the two detections are false positives ranked first.
  Builder r;
  r.Gt(1, {0, 0, 100, 100}).Gt(2, {200, 0, 300, 300});
  r.Dt({220, 20, 40, 40}, 0.95).Dt({230, 30, 40, 40}, 0.93).Dt({0, 0, 100, 100}, 0.9);
  const auto ev2 = r.Eval();
  // Recall reaches 0.5 at the third detection with precision 1/3: AP = 51/101 * 1/3.
  EXPECT_NEAR(ev2.stats[1], 51.0 / 101.0 / 3.0, 1e-12);
}

TEST(CocoTest, AreaRangesAreInclusiveAndUseTheStoredGtArea) {
  // Area 1024 = 32^2 counts as both small and medium.
  const auto edge = Builder().Gt(1, {0, 0, 32, 32}).Dt({0, 0, 32, 32}, 0.9).Eval();
  EXPECT_EQ(edge.stats[3], kOne);
  EXPECT_EQ(edge.stats[4], kOne);
  EXPECT_EQ(edge.stats[5], -1);
  // A 10x10 GT whose file says area 5000 is medium; the matching detection
  // (100 px) is kept because it is matched, so small has no GT at all.
  const auto stored = Builder().Gt(1, {0, 0, 10, 10}, 1, 1, false, 5000).Dt({0, 0, 10, 10}, 0.9).Eval();
  EXPECT_EQ(stored.stats[3], -1);
  EXPECT_EQ(stored.stats[4], kOne);
  // An unmatched detection outside the area range is ignored there: a large
  // false positive does not hurt AP small.
  const auto fp = Builder().Gt(1, {0, 0, 20, 20}).Dt({300, 300, 200, 200}, 0.99).Dt({0, 0, 20, 20}, 0.5).Eval();
  EXPECT_EQ(fp.stats[3], kOne);
  EXPECT_LT(fp.stats[0], 0.6);
}

TEST(CocoTest, TiesInScoreKeepFileOrder) {
  // Same score: a false positive first in the file halves the precision.
  const auto fp_first = Builder().Gt(1, {0, 0, 50, 50}).Dt({300, 300, 50, 50}, 0.5).Dt({0, 0, 50, 50}, 0.5).Eval();
  EXPECT_NEAR(fp_first.stats[0], 0.5, 1e-12);
  const auto tp_first = Builder().Gt(1, {0, 0, 50, 50}).Dt({0, 0, 50, 50}, 0.5).Dt({300, 300, 50, 50}, 0.5).Eval();
  EXPECT_EQ(tp_first.stats[0], kOne);
  // Across images, the concatenation is sorted stably too (image order, then score order).
  Builder two(2);
  two.Gt(1, {0, 0, 50, 50}, 1).Gt(2, {0, 0, 50, 50}, 2);
  two.Dt({300, 300, 50, 50}, 0.5, 1).Dt({0, 0, 50, 50}, 0.5, 2).Dt({0, 0, 50, 50}, 0.4, 1);
  // Order: fp (img 1), tp (img 2), tp (img 1): pr = [0, .5, .667] -> [.667, .667, .667].
  EXPECT_NEAR(two.Eval().stats[1], 2.0 / 3.0, 1e-12);
}

TEST(CocoTest, IouEqualToTheThresholdMatchesAndTiesGoToTheLaterGt) {
  // IoU exactly 0.5: a match at 0.50, none above.
  const auto half = Builder().Gt(1, {0, 0, 10, 10}).Dt({0, 0, 10, 20}, 0.9).Eval();
  EXPECT_EQ(BoxIou({0, 0, 10, 20}, {0, 0, 10, 10}, false), 0.5);
  EXPECT_EQ(half.stats[1], std::nextafter(1.0, 0.0));
  EXPECT_EQ(half.stats[2], 0.0);
  EXPECT_NEAR(half.stats[0], kOne / 10, 1e-15);
  // d1 overlaps both GTs equally (IoU 1/3) and takes the later one, GT 2, so
  // d2, a perfect box on GT 2, finds it taken: recall 0.5, AP = 51/101.
  CocoParams p;
  p.iou_thrs = {0.3};
  const auto tie = Builder().Gt(1, {0, 0, 10, 10}).Gt(2, {10, 0, 10, 10}).Dt({5, 0, 10, 10}, 0.9).Dt({10, 0, 10, 10}, 0.8).Eval(p);
  EXPECT_NEAR(tie.ApAtIou(0), 51.0 / 101.0, 1e-12);
  EXPECT_EQ(tie.Recall(0, 0, 0, 2), 0.5);
}

TEST(CocoTest, CustomThresholdsLeaveAp50AndAp75Undefined) {
  CocoParams p;
  p.iou_thrs = {0.1, 0.25, 0.4};
  const auto ev = Builder().Gt(1, {0, 0, 100, 100}).Dt({0, 0, 100, 100}, 0.9).Eval(p);
  EXPECT_EQ(ev.stats[0], kOne);
  EXPECT_EQ(ev.stats[1], -1);
  EXPECT_EQ(ev.stats[2], -1);
  EXPECT_EQ(ev.summary_lines[0], " Average Precision  (AP) @[ IoU=0.10:0.40 | area=   all | maxDets=100 ] = 1.000");
  EXPECT_EQ(ev.summary_lines[2], " Average Precision  (AP) @[ IoU=0.75      | area=   all | maxDets=100 ] = -1.000");
}

TEST(CocoTest, MaxDetsBoundRecallAndApUsesMaxDets100Literally) {
  Builder b;
  b.Gt(1, {0, 0, 50, 50}).Gt(2, {100, 0, 50, 50}).Dt({0, 0, 50, 50}, 0.9).Dt({100, 0, 50, 50}, 0.8);
  const auto ev = b.Eval();
  EXPECT_EQ(ev.stats[6], 0.5);  // AR1
  EXPECT_EQ(ev.stats[7], 1.0);  // AR10
  CocoParams p;
  p.max_dets = {1, 10, 50};
  const auto ev50 = b.Eval(p);
  EXPECT_EQ(ev50.stats[0], -1);  // the AP row asks for maxDets == 100, which is not in the list
  EXPECT_EQ(ev50.stats[1], 1.0);  // 2 / (2 + eps) rounds to 1, and lifts the first precision to 1
  EXPECT_EQ(ev50.summary_lines[1], " Average Precision  (AP) @[ IoU=0.50      | area=   all | maxDets= 50 ] = 1.000");
  p.max_dets = {1, 10};
  EXPECT_FALSE(EvaluateCoco(b.d, p).ok());
}

TEST(CocoTest, CategoriesAreSeparateUnlessUseCatsIsOff) {
  Builder b(1, 2);
  b.Gt(1, {0, 0, 50, 50}, 1, 1).Gt(2, {100, 0, 50, 50}, 1, 2).Dt({0, 0, 50, 50}, 0.9, 1, 2).Dt({100, 0, 50, 50}, 0.8, 1, 1);
  const auto ev = b.Eval();
  EXPECT_EQ(ev.stats[0], 0.0);  // every box has the wrong class
  EXPECT_EQ(ev.K, 2u);
  CocoParams p;
  p.use_cats = false;
  const auto any = b.Eval(p);
  EXPECT_EQ(any.K, 1u);
  EXPECT_NEAR(any.stats[0], 1.0, 1e-12);
  // A detection of a category the GT does not list is dropped, not counted as false.
  Builder c;
  c.Gt(1, {0, 0, 50, 50}).Dt({0, 0, 50, 50}, 0.5).Dt({0, 0, 50, 50}, 0.9, 1, 7);
  EXPECT_EQ(c.Eval().stats[0], kOne);
}

TEST(CocoFromFramesTest, HiddenGtBecomesCrowdAndMovingTracksAreKept) {
  // Frame at 1000 us: a visible car, a person mostly hidden behind it, a parked car.
  std::vector<io::Box> gt;
  auto box = [&](int64_t t, int64_t track, double x, double vis) {
    io::Box b;
    b.t_us = t, b.track_id = track, b.label = "car", b.x = x, b.y = 10, b.w = 20, b.h = 20, b.camera = "event";
    b.visibility = vis;
    gt.push_back(b);
  };
  box(0, 1, 0, 1.0), box(1000, 1, 10, 1.0);
  box(0, 2, 100, 0.2), box(1000, 2, 110, 0.2);
  box(0, 3, 200, 1.0), box(1000, 3, 200, 1.0);  // does not move
  io::Box dt = gt[1];
  dt.score = 0.9;
  io::Box on_hidden = gt[3];
  on_hidden.score = 0.8;
  const auto moving = MovingBoxes(gt, 2.0);
  EXPECT_EQ(moving.size(), 4u);
  FrameCocoOptions opt;
  opt.camera = "event";
  opt.min_visibility = 0.5;
  const CocoData d = CocoFromFrames({1000}, moving, {dt, on_hidden}, opt);
  ASSERT_EQ(d.gt.size(), 2u);
  EXPECT_FALSE(d.gt[0].iscrowd);
  EXPECT_TRUE(d.gt[1].iscrowd);
  // The hidden person need not be found, and the detection on it is not a false positive.
  auto ev = EvaluateCoco(d);
  ASSERT_TRUE(ev.ok());
  EXPECT_NEAR(ev->stats[0], 1.0, 1e-12);
  // Counting every box: the hidden one is a miss found by a lower-ranked detection.
  opt.min_visibility = 0;
  ev = EvaluateCoco(CocoFromFrames({1000}, moving, {dt, on_hidden}, opt));
  ASSERT_TRUE(ev.ok());
  EXPECT_NEAR(ev->stats[0], 1.0, 1e-12);
  ev = EvaluateCoco(CocoFromFrames({1000}, moving, {dt}, opt));
  EXPECT_LT(ev->stats[0], 0.6);
}

TEST(CocoTest, DetectionsOnUnknownImagesAreRefused) {
  Builder b;
  b.Gt(1, {0, 0, 50, 50}).Dt({0, 0, 50, 50}, 0.5, 9);
  const auto r = EvaluateCoco(b.d);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("image 9"), std::string::npos);
}

TEST(CocoTest, ThousandImagesEvaluateToTheSameAsOne) {
  // The same perfect image repeated: every image contributes alike.
  Builder b(1000);
  int64_t id = 1;
  for (int64_t i = 1; i <= 1000; ++i)
    for (int k = 0; k < 5; ++k) {
      const CocoBox box{10.0 + 60 * k, 20, 40, 40};
      b.Gt(id++, box, i);
      b.Dt(box, 0.5 + 0.1 * k, i);
    }
  const auto ev = b.Eval();
  EXPECT_NEAR(ev.stats[0], 1.0, 1e-12);
  EXPECT_EQ(ev.stats[8], 1.0);
  EXPECT_EQ(ev.stats[6], 0.2);
}

class CocoJsonTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string p = test::ScratchDir("coco_json") + "/" + name;
    std::ofstream(p) << text;
    return p;
  }
};

TEST_F(CocoJsonTest, ReadsDatasetAndBothResultForms) {
  const std::string gt = Write("gt.json", R"({"images":[{"id":1,"width":640,"height":480}],
    "categories":[{"id":3,"name":"car"}],
    "annotations":[{"id":1,"image_id":1,"category_id":3,"bbox":[10,10,100,50],"area":5000,"iscrowd":0}]})");
  auto d = ReadCocoGroundTruth(gt);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->category_names[0], "car");
  ASSERT_EQ(d->gt.size(), 1u);
  EXPECT_EQ(d->gt[0].area, 5000);
  const std::string list = Write("dt.json", R"([{"image_id":1,"category_id":3,"bbox":[10,10,100,50],"score":0.7}])");
  ASSERT_TRUE(ReadCocoDetections(list, &*d).ok());
  const std::string dict = Write("dt2.json", R"({"annotations":[{"id":4,"image_id":1,"category_id":3,"bbox":[10,10,100,50]}]})");
  ASSERT_TRUE(ReadCocoDetections(dict, &*d).ok());
  ASSERT_EQ(d->dt.size(), 2u);
  EXPECT_EQ(d->dt[1].score, 1.0);
  const auto ev = EvaluateCoco(*d);
  ASSERT_TRUE(ev.ok());
  const auto j = CocoEvaluationJson(*ev, *d);
  EXPECT_EQ(j["per_category"][0]["name"], "car");
  EXPECT_TRUE(j["per_iou"].contains("0.5"));
  EXPECT_TRUE(j["per_iou"].contains("0.95"));
  EXPECT_EQ(j["AP"].get<double>(), ev->stats[0]);
}

TEST_F(CocoJsonTest, MalformedFilesNameLineAndElement) {
  const std::string bad = Write("bad.json", "{\"images\": [\n  {\"id\": 1},\n  {\"id\": 2,,}\n]}");
  auto r = ReadCocoGroundTruth(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("bad.json:3:"), std::string::npos) << r.status().message();
  const std::string box = Write("box.json", R"({"images":[{"id":1}],"categories":[{"id":1}],
    "annotations":[{"id":1,"image_id":1,"category_id":1,"bbox":[0,0,1,1]},{"id":2,"image_id":1,"category_id":1,"bbox":[0,0,"w",1]}]})");
  r = ReadCocoGroundTruth(box);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("annotations[1].bbox[2]"), std::string::npos) << r.status().message();
  const std::string noimages = Write("noimg.json", R"({"annotations":[],"categories":[]})");
  r = ReadCocoGroundTruth(noimages);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("\"images\""), std::string::npos);
  CocoData d;
  const std::string dt = Write("dtbad.json", R"([{"image_id":1,"category_id":1,"bbox":[0,0,1,1],"score":"high"}])");
  const Status st = ReadCocoDetections(dt, &d);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("results[0].score"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace saccade::eval

namespace saccade::eval {
namespace {

TEST(CocoPoolingTest, PooledSequencesEvaluateAsOneDatasetOfTheirImages) {
  // Two sequences that both number their images and GT from 1.
  const CocoData a = Builder().Gt(1, {10, 10, 100, 100}).Dt({10, 10, 100, 100}, 0.9).d;
  const CocoData b = Builder().Gt(1, {0, 0, 50, 50}).Dt({300, 300, 50, 50}, 0.95).d;
  CocoData pooled;
  AppendCocoData(a, &pooled);
  AppendCocoData(b, &pooled);
  EXPECT_EQ(pooled.image_ids, (std::vector<int64_t>{1, 2}));
  ASSERT_EQ(pooled.gt.size(), 2u);
  EXPECT_EQ(pooled.gt[1].id, 2);
  EXPECT_EQ(pooled.gt[1].image_id, 2);
  EXPECT_EQ(pooled.category_ids, (std::vector<int64_t>{1}));
  // The same data written as one dataset by hand.
  const CocoData whole =
      Builder(2).Gt(1, {10, 10, 100, 100}, 1).Dt({10, 10, 100, 100}, 0.9, 1).Gt(2, {0, 0, 50, 50}, 2).Dt({300, 300, 50, 50}, 0.95, 2).d;
  const auto pe = EvaluateCoco(pooled), we = EvaluateCoco(whole);
  ASSERT_TRUE(pe.ok() && we.ok());
  EXPECT_EQ(pe->stats, we->stats);
  // Not the mean of the sequences' APs: the false positive of b outranks a's hit.
  const auto ae = EvaluateCoco(a), be = EvaluateCoco(b);
  EXPECT_NE(pe->stats[0], 0.5 * (ae->stats[0] + be->stats[0]));
}

TEST(CocoPoolingTest, DataFileRoundTripsGroundTruthDetectionsAndParameters) {
  const CocoData d = Builder(2, 2).Gt(3, {1, 2, 30, 40}, 2, 2, true, 99).Dt({5, 6, 7, 8}, 0.25, 1, 1).d;
  const std::string path = test::ScratchDir("coco_pooling") + "/data.json";
  std::ofstream(path) << CocoDataJson(d, {{"iou_thrs", {0.1, 0.25}}}).dump();
  nlohmann::json whole;
  auto r = ReadCocoData(path, &whole);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->image_ids, d.image_ids);
  EXPECT_EQ(r->category_names, d.category_names);
  ASSERT_EQ(r->gt.size(), 1u);
  EXPECT_EQ(r->gt[0].id, 3);
  EXPECT_TRUE(r->gt[0].iscrowd);
  EXPECT_EQ(r->gt[0].area, 99);
  ASSERT_EQ(r->dt.size(), 1u);
  EXPECT_EQ(r->dt[0].score, 0.25);
  EXPECT_EQ(r->dt[0].bbox.h, 8);
  EXPECT_EQ(whole["iou_thrs"][1], 0.25);
}

}  // namespace
}  // namespace saccade::eval
