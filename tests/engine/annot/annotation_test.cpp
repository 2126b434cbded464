#include "engine/annot/annotation.h"

#include <gtest/gtest.h>

#include "engine/annot/cross_camera.h"
#include "engine/annot/document.h"
#include "engine/annot/frame_sampling.h"
#include "tests/support/annotation_sets.h"

namespace saccade::annot {
namespace {

using test::AnnotFrame;

Object Track(std::vector<Keyframe> k) {
  Object o;
  o.id = 1;
  o.label = "car";
  o.keyframes = std::move(k);
  return o;
}

TEST(InterpolationTest, LinearBetweenKeyframesHoldAfterAndBeforeOutside) {
  Object o = Track({{0, {10, 20, 40, 30}}, {100000, {30, 40, 60, 50}}, {200000, {0, 0, 1, 1}, true}});
  EXPECT_FALSE(StateAt(o, -1));
  auto s = StateAt(o, 25000);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->box.x, 15);
  EXPECT_DOUBLE_EQ(s->box.y, 25);
  EXPECT_DOUBLE_EQ(s->box.w, 45);
  EXPECT_DOUBLE_EQ(s->box.h, 35);
  EXPECT_FALSE(s->keyframe);
  EXPECT_TRUE(StateAt(o, 100000)->keyframe);
  // Towards an outside keyframe the box holds; from it on the object is gone.
  EXPECT_EQ(StateAt(o, 150000)->box, (Rect{30, 40, 60, 50}));
  EXPECT_FALSE(StateAt(o, 200000));
  EXPECT_FALSE(StateAt(o, 900000));
  // Without an outside keyframe the last box holds to the end.
  o.keyframes.pop_back();
  EXPECT_EQ(StateAt(o, 900000)->box, (Rect{30, 40, 60, 50}));
}

// Imported times can be anywhere in int64: interpolation, nearest frames and
// shape intervals stay defined (UBSan: signed overflow), and Validate names them.
TEST(InterpolationTest, TimesAtTheEndsOfInt64AreDefined) {
  const int64_t lo = INT64_MIN, hi = INT64_MAX;
  Object o = Track({{lo, {0, 0, 10, 10}}, {hi, {20, 0, 10, 10}}});
  auto s = StateAt(o, 0);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->box.x, 10, 1e-9);
  EXPECT_EQ(NearestFrame({lo, hi}, 0), 1);  // 2^63 - 1 after, 2^63 before
  EXPECT_EQ(NearestFrame({lo, hi}, -1), 0);
  Object shape = o;
  shape.kind = ObjectKind::kShape;
  shape.keyframes.pop_back();
  EXPECT_FALSE(StateAt(shape, hi, 1000));
  EXPECT_TRUE(StateAt(shape, lo + 1000, 1000));
  auto iv = VisibleIntervals(shape, 0, 1000);
  ASSERT_EQ(iv.size(), 1u);
  EXPECT_EQ(iv[0], std::make_pair(lo, lo + 1001));
  Annotations a;
  a.labels.push_back({"car", "", {}});
  a.objects.push_back(o);
  auto problems = Validate(a);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0], "object 1, keyframe 0 (t -9223372036854775808 us): the time is beyond +-9007199254740992 us");
}

TEST(InterpolationTest, AttributesAndOcclusionComeFromThePreviousKeyframe) {
  Object o = Track({{0, {0, 0, 10, 10}, false, true, {{"moving", "true"}}}, {100, {10, 0, 10, 10}, false, false, {{"moving", "false"}}}});
  o.attributes = {{"color", "red"}};
  auto s = StateAt(o, 99);
  EXPECT_TRUE(s->occluded);
  EXPECT_EQ(s->attributes, (AttributeValues{{"color", "red"}, {"moving", "true"}}));
  EXPECT_FALSE(StateAt(o, 100)->occluded);
}

TEST(InterpolationTest, ShapesAreSeenOnlyAtTheirTime) {
  Object o = Track({{5000, {1, 2, 3, 4}}});
  o.kind = ObjectKind::kShape;
  EXPECT_TRUE(StateAt(o, 5000));
  EXPECT_FALSE(StateAt(o, 5001));
  EXPECT_TRUE(StateAt(o, 5400, 500));
}

TEST(KeyframeEditTest, SetBoxOutsideRemoveAndNavigate) {
  Object o = Track({{0, {0, 0, 10, 10}}, {100, {100, 0, 10, 10}}});
  SetBoxAt(&o, 50, {40, 5, 10, 10});
  ASSERT_EQ(o.keyframes.size(), 3u);
  EXPECT_EQ(o.keyframes[1].t_us, 50);
  EXPECT_EQ(StateAt(o, 25)->box.x, 20);
  SetOutsideAt(&o, 60, true);
  EXPECT_FALSE(StateAt(o, 70));
  EXPECT_EQ(o.keyframes[2].box, (Rect{52, 4, 10, 10}));  // the outside keyframe keeps the box it hides
  EXPECT_EQ(StateAt(o, 100)->box.x, 100);
  EXPECT_EQ(NextKeyframe(o, 50), 60);
  EXPECT_EQ(PreviousKeyframe(o, 50), 0);
  EXPECT_FALSE(NextKeyframe(o, 100));
  EXPECT_TRUE(RemoveKeyframeAt(&o, 60));
  EXPECT_FALSE(RemoveKeyframeAt(&o, 61));
  EXPECT_DOUBLE_EQ(StateAt(o, 75)->box.x, 70);
}

TEST(KeyframeEditTest, RedundantKeyframesGoAndTheTrackStaysTheSame) {
  Object o = Track({});
  for (int f = 0; f <= 10; ++f) o.keyframes.push_back({f * 10, {f * 2.0, 5, 10, 10}});
  for (int f = 11; f <= 14; ++f) o.keyframes.push_back({f * 10, {20, 5 + (f - 10) * 3.0, 10, 10}});
  o.keyframes.push_back({150, {20, 17, 10, 10}, true});
  o.keyframes.push_back({160, {20, 17, 10, 10}, true});
  const Object before = o;
  RemoveRedundantKeyframes(&o);
  ASSERT_EQ(o.keyframes.size(), 4u);
  EXPECT_EQ(o.keyframes[0].t_us, 0);
  EXPECT_EQ(o.keyframes[1].t_us, 100);
  EXPECT_EQ(o.keyframes[2].t_us, 140);
  EXPECT_TRUE(o.keyframes[3].outside);
  for (int t = 0; t <= 170; ++t) {
    auto a = StateAt(before, t), b = StateAt(o, t);
    ASSERT_EQ(a.has_value(), b.has_value()) << t;
    if (a) {
      EXPECT_NEAR(a->box.x, b->box.x, 1e-9) << t;
      EXPECT_NEAR(a->box.y, b->box.y, 1e-9) << t;
    }
  }
}

TEST(ValidateTest, NamesEachProblem) {
  Annotations a = test::SyntheticAnnotations();
  EXPECT_TRUE(Validate(a).empty());
  a.objects[0].keyframes[1].t_us = a.objects[0].keyframes[0].t_us;
  a.objects[1].keyframes[0].box = {340, 0, 20, 10};
  a.objects[2].label = "bus";
  a.objects[3].keyframes[0].attributes["pose"] = "sitting";
  a.objects[0].attributes["moving"] = "true";
  const auto p = Validate(a);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0], "object 3: attribute 'moving' is mutable, so it belongs to keyframes");
  EXPECT_EQ(p[1], "object 3, keyframe 1 (t 0 us): keyframe times are not strictly increasing");
  EXPECT_EQ(p[2], "object 7, keyframe 0 (t 66666 us): the box (340, 0, 20 x 10) leaves the 346 x 260 image of camera 'event'");
  EXPECT_EQ(p[3], "object 9: label 'bus' is not in the label set");
  EXPECT_EQ(p[4], "object 11, keyframe 0 (t 966657 us): attribute 'pose' is 'sitting', not one of its values");
  Status s = CheckValid(a, "x.json");
  EXPECT_EQ(s.code(), StatusCode::kBadInput);
  EXPECT_NE(s.message().find("x.json: 5 problems: "), std::string::npos);
}

TEST(ValidateTest, TextMustBeUtf8) {
  EXPECT_TRUE(IsValidUtf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9a\x97"));
  for (const char* bad : {"\xff", "\xc3", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "a\x80"})
    EXPECT_FALSE(IsValidUtf8(bad)) << bad;
  Annotations a = test::SyntheticAnnotations();
  a.objects[0].keyframes[0].attributes["moving"] = "\xff";
  const auto p = Validate(a);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "object 3: the value of an attribute is not valid UTF-8");
}

TEST(DocumentTest, UndoRedoRestoreExactlyAndNotify) {
  Document d(test::SyntheticAnnotations());
  const Annotations original = d.annotations();
  std::vector<std::string> seen;
  d.on_change = [&](const Command& c) { seen.push_back(c.name); };
  Object o = *d.annotations().object(3);
  SetBoxAt(&o, AnnotFrame(3), {20, 20, 40, 30});
  EXPECT_TRUE(d.put(o, "Move box"));
  EXPECT_FALSE(d.put(o, "Move box"));  // no change, no command
  EXPECT_TRUE(d.remove(7, "Delete"));
  Object n;
  n.id = d.annotations().next_id();
  n.label = "person";
  n.keyframes = {{0, {1, 1, 5, 5}}};
  EXPECT_EQ(n.id, 12);
  EXPECT_TRUE(d.put(n, "Draw"));
  EXPECT_EQ(d.annotations().objects.size(), 4u);
  EXPECT_TRUE(d.modified());
  EXPECT_EQ(d.undo_name(), "Draw");
  ASSERT_TRUE(d.undo());
  ASSERT_TRUE(d.undo());
  ASSERT_TRUE(d.undo());
  EXPECT_FALSE(d.undo());
  EXPECT_EQ(d.annotations(), original);
  ASSERT_TRUE(d.redo());
  EXPECT_EQ(d.annotations().object(3)->keyframes.size(), 6u);
  EXPECT_EQ(d.redo_name(), "Delete");
  // A new command clears what could be redone.
  std::vector<Label> labels = d.annotations().labels;
  labels.push_back({"bike", "#000000", {}});
  EXPECT_TRUE(d.set_labels(labels, "Add label"));
  EXPECT_FALSE(d.can_redo());
  EXPECT_EQ(seen, (std::vector<std::string>{"Move box", "Delete", "Draw", "Draw", "Delete", "Move box", "Move box",
                                            "Add label"}));
  ASSERT_TRUE(d.undo());
  EXPECT_EQ(d.annotations().labels.size(), 2u);
}

TEST(DocumentTest, ReplaceAllIsOneUndoableStep) {
  Document d(test::SyntheticAnnotations());
  Annotations other;
  other.labels = {{"dog", "#123456", {}}};
  other.objects = {Track({{0, {0, 0, 5, 5}}})};
  other.objects[0].label = "dog";
  ASSERT_TRUE(d.replace_all(other, "Import"));
  EXPECT_EQ(d.annotations(), other);
  ASSERT_TRUE(d.undo());
  EXPECT_EQ(d.annotations(), test::SyntheticAnnotations());
}

TEST(FrameSamplingTest, NearestFrameAndSamples) {
  const std::vector<int64_t> f{0, 100, 200};
  EXPECT_EQ(NearestFrame(f, -5), 0);
  EXPECT_EQ(NearestFrame(f, 50), 0);
  EXPECT_EQ(NearestFrame(f, 51), 1);
  EXPECT_EQ(NearestFrame(f, 500), 2);
  EXPECT_EQ(NearestFrame({}, 5), -1);
  const Annotations a = test::SyntheticAnnotations();
  const auto frames = FrameTimes(a, "event");
  ASSERT_EQ(frames.size(), 30u);
  const auto s = SampleAtFrames(*a.object(3), frames);
  size_t visible = 0;
  for (const auto& x : s) visible += x.has_value();
  EXPECT_EQ(visible, 25u);  // frames 0-9 and 15-29
  EXPECT_DOUBLE_EQ(AnnotatedFraction(a, "event", frames), 1.0);  // the person covers the car's gap
  EXPECT_DOUBLE_EQ(AnnotatedFraction(a, "rgb", frames), 0.0);
  using Iv = std::vector<std::pair<int64_t, int64_t>>;
  EXPECT_EQ(VisibleIntervals(*a.object(3), AnnotFrame(30)), (Iv{{0, AnnotFrame(10)}, {AnnotFrame(15), AnnotFrame(30)}}));
  EXPECT_EQ(VisibleIntervals(*a.object(9), AnnotFrame(30), 100), (Iv{{AnnotFrame(7) - 100, AnnotFrame(7) + 101}}));
  EXPECT_EQ(CoveredIntervals(a, "event", AnnotFrame(30)), (Iv{{0, AnnotFrame(30)}}));
}

}  // namespace
}  // namespace saccade::annot

namespace saccade::annot {
namespace {

TEST(CrossCameraTest, BoxesGoThroughTheRigBothWays) {
  Rig rig;
  rig.event_camera = CameraModel(640, 480, 500.0, 500.0, 319.5, 239.5);
  rig.rgb_camera = CameraModel(1280, 720, 900.0, 900.0, 639.5, 359.5);
  rig.rgb_from_event.translation = Eigen::Vector3d(-0.1, 0, 0);
  // At 5 m: X = (300 - 319.5) / 500 * 5 = -0.195 m, so u' = 900 (X - 0.1) / 5 + 639.5 = 586.4;
  // 40 px are 0.4 m, i.e. 72 px in the RGB camera.
  auto b = DeriveBox({300, 220, 40, 40}, "event", "rgb", rig, 5.0);
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->x, 586.4, 1e-6);
  EXPECT_NEAR(b->y, 324.4, 1e-6);
  EXPECT_NEAR(b->w, 72, 1e-6);
  EXPECT_NEAR(b->h, 72, 1e-6);
  auto back = DeriveBox(*b, "rgb", "event", rig, 5.0);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->x, 300, 1e-6);
  EXPECT_NEAR(back->w, 40, 1e-6);
  EXPECT_FALSE(DeriveBox({300, 220, 40, 40}, "event", "rgb", rig, 0.001));  // far outside the RGB image
  Object o = test::SyntheticAnnotations().objects[0];
  auto d = DeriveObject(o, rig, 99, 5.0);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->camera, "rgb");
  EXPECT_EQ(d->id, 99);
  EXPECT_EQ(d->keyframes.size(), o.keyframes.size());
  EXPECT_TRUE(d->keyframes[2].outside);
}

}  // namespace
}  // namespace saccade::annot
