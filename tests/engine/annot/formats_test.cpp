#include "engine/annot/formats.h"

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "engine/annot/frame_sampling.h"
#include "engine/annot/saccade_json.h"
#include "engine/eval/coco.h"
#include "engine/eval/coco_json.h"
#include "tests/support/annotation_sets.h"
#include "tests/support/test_data.h"

namespace saccade::annot {
namespace {

namespace fs = std::filesystem;

std::string Scratch(const std::string& name) { return test::ScratchDir("annot_formats") + "/" + name; }

void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// What every frame shows: "label id x y w h occluded attributes", sorted.
std::vector<std::string> FrameView(const Annotations& a, const std::vector<int64_t>& frames, bool ids, bool occlusion,
                                   bool attributes, int decimals = 6) {
  std::vector<std::string> out;
  for (const auto& o : a.objects) {
    const auto s = SampleAtFrames(o, frames);
    for (size_t f = 0; f < s.size(); ++f) {
      if (!s[f]) continue;
      std::string attrs;
      if (attributes)
        for (const auto& [k, v] : s[f]->attributes) attrs += k + "=" + v + ";";
      out.push_back(fmt::format("{} {} {} {:.{}f} {:.{}f} {:.{}f} {:.{}f} {} {}", f, o.label, ids ? o.id : 0, s[f]->box.x,
                                decimals, s[f]->box.y, decimals, s[f]->box.w, decimals, s[f]->box.h, decimals,
                                occlusion && s[f]->occluded, attrs));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// One line per box, so a failing comparison shows the lines that differ.
std::string Lines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

Annotations Import(const std::string& path, std::vector<std::string>* notes = nullptr) {
  auto r = ImportAnnotations(path);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  if (!r.ok()) return {};
  if (notes) *notes = r->notes;
  return std::move(r).value().annotations;
}

const Annotations kSet = test::SyntheticAnnotations();
const std::vector<int64_t> kFrames = kSet.cameras.front().frame_times_us;

TEST(AnnotFormatsTest, SaccadeJsonIsLossless) {
  Annotations a = kSet;
  a.objects[0].locked = true;
  a.objects[1].hidden = true;
  a.objects[2].z_order = 3;
  a.objects[2].source = "auto";
  a.cameras.push_back({"rgb", 640, 480, {5, 10}});
  const std::string path = Scratch("set.json");
  ASSERT_TRUE(ExportAnnotations(a, path, Format::kSaccade).ok());
  EXPECT_EQ(*DetectFormat(path), Format::kSaccade);
  EXPECT_EQ(Import(path), a);
  // Equal annotations give equal bytes.
  EXPECT_EQ(ReadText(path), FormatSaccadeJson(Import(path)));
}

TEST(AnnotFormatsTest, CvatVideoRoundTripIsExact) {
  const std::string path = Scratch("cvat/annotations.xml");
  fs::create_directories(fs::path(path).parent_path());
  auto notes = ExportAnnotations(kSet, path, Format::kCvatVideo);
  ASSERT_TRUE(notes.ok()) << notes.status().ToString();
  EXPECT_TRUE(notes->empty());
  EXPECT_EQ(*DetectFormat(path), Format::kCvatVideo);
  const std::string xml = ReadText(path);
  // CVAT's layout: an outside keyframe on the frame after the last visible one, shapes as one-frame tracks.
  EXPECT_NE(xml.find("<box frame=\"10\" xtl=\"30\" ytl=\"25\" xbr=\"74\" ybr=\"57\" outside=\"1\" occluded=\"1\" "
                     "keyframe=\"1\""),
            std::string::npos);
  EXPECT_NE(xml.find("<box frame=\"8\" xtl=\"200\" ytl=\"150\" xbr=\"250\" ybr=\"190\" outside=\"1\""), std::string::npos);
  EXPECT_NE(xml.find("<values>red\nblue</values>"), std::string::npos);
  EXPECT_NE(xml.find("<attribute name=\"color\">red</attribute>"), std::string::npos);
  Annotations back = Import(path);
  EXPECT_EQ(back.labels, kSet.labels);
  EXPECT_EQ(back.cameras, kSet.cameras);
  ASSERT_EQ(back.objects.size(), kSet.objects.size());
  for (size_t i = 0; i < back.objects.size(); ++i) EXPECT_EQ(back.objects[i], kSet.objects[i]) << i;
}

TEST(AnnotFormatsTest, CocoRoundTripKeepsBoxesTracksAndValues) {
  const std::string path = Scratch("coco.json");
  auto notes = ExportAnnotations(kSet, path, Format::kCoco);
  ASSERT_TRUE(notes.ok()) << notes.status().ToString();
  EXPECT_EQ(*DetectFormat(path), Format::kCoco);
  std::vector<std::string> in_notes;
  Annotations back = Import(path, &in_notes);
  EXPECT_EQ(back.cameras, kSet.cameras);
  EXPECT_EQ(Lines(FrameView(back, kFrames, false, true, true)), Lines(FrameView(kSet, kFrames, false, true, true)));
  // Tracks come back with their ids and keyframes (CVAT's keyframe attribute).
  EXPECT_EQ(back.object(3)->keyframes, kSet.object(3)->keyframes);
  EXPECT_EQ(back.object(7)->keyframes, kSet.object(7)->keyframes);
  EXPECT_EQ(back.object(3)->attributes, kSet.object(3)->attributes);
  // The specifications are lost: the attributes come back as text, mutable where they changed.
  ASSERT_TRUE(back.label("car")->attribute("moving"));
  EXPECT_TRUE(back.label("car")->attribute("moving")->is_mutable);
  EXPECT_FALSE(back.label("car")->attribute("color")->is_mutable);
  EXPECT_EQ(back.label("car")->attribute("color")->type, AttrType::kText);
  ASSERT_EQ(in_notes.size(), 1u);
  EXPECT_EQ(in_notes[0], "attributes without a specification, added as text: car.color, car.moving, person.pose, person.tag");
}

TEST(AnnotFormatsTest, CocoExportEvaluatesToApOneAgainstItself) {
  const std::string path = Scratch("coco_self.json");
  ASSERT_TRUE(ExportAnnotations(kSet, path, Format::kCoco).ok());
  auto gt = eval::ReadCocoGroundTruth(path);
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  eval::CocoData d = std::move(gt).value();
  EXPECT_EQ(d.image_ids.size(), 30u);
  EXPECT_EQ(d.gt.size(), FrameView(kSet, kFrames, false, false, false).size());
  ASSERT_TRUE(eval::ReadCocoDetections(path, &d).ok());
  auto ev = eval::EvaluateCoco(d);
  ASSERT_TRUE(ev.ok());
  EXPECT_NEAR(ev->stats[0], 1.0, 1e-12);
  EXPECT_NEAR(ev->stats[1], 1.0, 1e-12);
}

TEST(AnnotFormatsTest, YoloRoundTripKeepsTheBoxesOfEveryFrame) {
  const std::string dir = Scratch("yolo");
  auto notes = ExportAnnotations(kSet, dir, Format::kYolo);
  ASSERT_TRUE(notes.ok()) << notes.status().ToString();
  EXPECT_EQ(*DetectFormat(dir), Format::kYolo);
  EXPECT_EQ(ReadText(dir + "/obj.names"), "car\nperson\n");
  EXPECT_EQ(ReadText(dir + "/obj_train_data/frame_000007.txt"),
            // car (30, 25, 44 x 32) held; person halfway between frames 2 and 12: (110, 102, 21 x 51)
            "0 0.15028901734104047 0.1576923076923077 0.12716763005780346 0.12307692307692308\n"
            "1 0.34826589595375723 0.49038461538461536 0.06069364161849711 0.19615384615384615\n"
            "0 0.6502890173410405 0.6538461538461539 0.14450867052023122 0.15384615384615385\n");
  Annotations back = Import(dir);
  EXPECT_EQ(back.cameras, kSet.cameras);
  EXPECT_EQ(Lines(FrameView(back, kFrames, false, false, false)), Lines(FrameView(kSet, kFrames, false, false, false)));
  for (const auto& o : back.objects) EXPECT_EQ(o.kind, ObjectKind::kShape);
}

TEST(AnnotFormatsTest, MotRoundTripKeepsTracksAndOcclusion) {
  const std::string dir = Scratch("mot");
  ASSERT_TRUE(ExportAnnotations(kSet, dir, Format::kMot).ok());
  EXPECT_EQ(*DetectFormat(dir), Format::kMot);
  const std::string gt = ReadText(dir + "/gt/gt.txt");
  EXPECT_EQ(gt.substr(0, gt.find('\n')), "1,3,10,20,40,30,1,1,1");
  EXPECT_NE(gt.find("6,3,30,25,44,32,1,1,0\n"), std::string::npos);  // occluded: visibility 0
  Annotations back = Import(dir);
  EXPECT_EQ(Lines(FrameView(back, kFrames, true, true, false)), Lines(FrameView(kSet, kFrames, true, true, false)));
  // The keyframes interpolation needs come back, not one per frame.
  EXPECT_EQ(back.object(7)->keyframes.size(), kSet.object(7)->keyframes.size());
  EXPECT_EQ(back.object(9)->kind, ObjectKind::kShape);
  // A gt.txt on its own works too.
  EXPECT_EQ(Lines(FrameView(Import(dir + "/gt/gt.txt"), kFrames, true, true, false)), Lines(FrameView(kSet, kFrames, true, true, false)));
}

TEST(AnnotFormatsTest, EventBoxNpyAndCsvRoundTrips) {
  const std::string npy = Scratch("boxes/seq_bbox.npy");
  fs::create_directories(fs::path(npy).parent_path());
  ASSERT_TRUE(ExportAnnotations(kSet, npy, Format::kNpy).ok());
  EXPECT_EQ(*DetectFormat(npy), Format::kNpy);
  EXPECT_EQ(ReadText(Scratch("boxes/seq_bbox_label_map.json")), "{\n \"0\": \"car\",\n \"1\": \"person\"\n}\n");
  Annotations back = Import(npy);
  EXPECT_EQ(back.cameras.front().frame_times_us, kFrames);
  // 32-bit floats: equal to 1e-4 px at these coordinates.
  EXPECT_EQ(Lines(FrameView(back, kFrames, true, false, false, 4)), Lines(FrameView(kSet, kFrames, true, false, false, 4)));
  EXPECT_EQ(back.object(11)->kind, ObjectKind::kShape);

  const std::string csv = Scratch("boxes.csv");
  ASSERT_TRUE(ExportAnnotations(kSet, csv, Format::kBoxesCsv).ok());
  EXPECT_EQ(*DetectFormat(csv), Format::kBoxesCsv);
  back = Import(csv);
  EXPECT_EQ(Lines(FrameView(back, kFrames, true, false, false)), Lines(FrameView(kSet, kFrames, true, false, false)));
}

TEST(AnnotFormatsTest, DetectorBoxesCsvBecomesTracksWithScores) {
  const std::string csv = Scratch("detections.csv");
  WriteText(csv,
            "t_us,track_id,class,x,y,w,h,score,camera\n"
            "0,4,car,10,10,20,20,0.9,event\n"
            "100,4,car,20,10,20,20,0.8,event\n"
            "200,4,car,30,10,20,20,0.7,event\n"
            "100,-1,person,5,5,5,5,1,rgb\n");
  std::vector<std::string> notes;
  Annotations a = Import(csv, &notes);
  ASSERT_EQ(a.objects.size(), 2u);
  const Object& car = a.objects[0];
  EXPECT_EQ(car.kind, ObjectKind::kTrack);
  EXPECT_EQ(car.keyframes.size(), 3u);  // scores change, so no keyframe is redundant
  EXPECT_EQ(StateAt(car, 150)->attributes.at("score"), "0.8");
  EXPECT_EQ(a.objects[1].camera, "rgb");
  EXPECT_EQ(a.objects[1].kind, ObjectKind::kShape);
  EXPECT_EQ(a.cameras.size(), 2u);
}

TEST(AnnotFormatsTest, ACameraColumnIsKeptAndCameraSelectsItsRows) {
  const std::string csv = Scratch("two_cameras.csv");
  // Track 7 is on both cameras, as the simulator writes it; its RGB rows are far
  // outside a 640-wide event sensor.
  WriteText(csv,
            "t_us,track_id,class,x,y,w,h,score,camera\n"
            "0,7,cyclist,100,50,20,40,1,event\n"
            "100,7,cyclist,104,50,20,40,1,event\n"
            "0,7,cyclist,1279,120,45,90,1,rgb\n"
            "100,7,cyclist,1270,120,45,90,1,rgb\n"
            "100,8,car,900,300,80,60,1,rgb\n");
  ImportOptions opt;
  opt.camera = "event";
  auto r = ImportAnnotations(csv, opt);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->annotations.objects.size(), 1u);
  const Object& o = r->annotations.objects[0];
  EXPECT_EQ(o.camera, "event");
  EXPECT_DOUBLE_EQ(StateAt(o, 0)->box.x, 100);
  EXPECT_DOUBLE_EQ(StateAt(o, 100)->box.x, 104);
  ASSERT_EQ(r->annotations.cameras.size(), 1u);
  EXPECT_EQ(r->annotations.cameras[0].name, "event");
  opt.camera = "rgb";
  r = ImportAnnotations(csv, opt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->annotations.objects.size(), 2u);
  for (const auto& x : r->annotations.objects) EXPECT_EQ(x.camera, "rgb");
  // A camera the file does not have is refused, not filled with the others' rows.
  opt.camera = "left";
  r = ImportAnnotations(csv, opt);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no boxes on camera 'left'"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("event, rgb"), std::string::npos);
  // Rows without a camera go where --camera says.
  const std::string plain = Scratch("no_camera.csv");
  WriteText(plain, "t_us,track_id,class,x,y,w,h,score\n0,1,car,1,2,3,4,1\n");
  r = ImportAnnotations(plain, opt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->annotations.objects.at(0).camera, "left");
}

TEST(AnnotFormatsTest, CvatVideoWithMixedShapesImportsItsBoxTracksThroughTheFrameFilter) {
  // A CVAT 1.1 video task over source frames 10, 13, 16, ... (start_frame 10, step 3) that
  // mixes a box track with points, polyline and skeleton tracks and a tag.
  const std::string xml = Scratch("mixed.xml");
  WriteText(xml, R"(<?xml version="1.0" encoding="utf-8"?>
<annotations>
  <version>1.1</version>
  <meta><task><size>5</size><mode>interpolation</mode><start_frame>10</start_frame><stop_frame>22</stop_frame>
    <frame_filter>step=3</frame_filter>
    <labels><label><name>car</name><type>rectangle</type><attributes/></label>
            <label><name>hand</name><type>points</type><attributes/></label></labels>
    <original_size><width>1280</width><height>720</height></original_size></task></meta>
  <track id="0" label="car" source="manual">
    <box frame="0" keyframe="1" outside="0" occluded="0" xtl="10" ytl="20" xbr="50" ybr="60" z_order="0"/>
    <box frame="2" keyframe="1" outside="0" occluded="1" xtl="30" ytl="20" xbr="70" ybr="60" z_order="0"/>
    <box frame="3" keyframe="1" outside="1" occluded="0" xtl="30" ytl="20" xbr="70" ybr="60" z_order="0"/>
  </track>
  <track id="1" label="hand" source="manual">
    <points frame="0" keyframe="1" outside="0" occluded="0" points="1,2;3,4" z_order="0"/>
  </track>
  <track id="2" label="hand" source="manual">
    <polyline frame="1" keyframe="1" outside="0" occluded="0" points="1,2;3,4" z_order="0"/>
  </track>
  <track id="3" label="hand" source="manual">
    <skeleton frame="0" keyframe="1" outside="0" occluded="0" z_order="0">
      <points label="1" outside="0" occluded="0" keyframe="1" points="5,6"/>
    </skeleton>
  </track>
  <tag frame="1" label="car" source="manual"/>
</annotations>
)");
  ImportOptions opt;
  opt.frame_period_us = 1000;
  auto r = ImportAnnotations(xml, opt);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->annotations.objects.size(), 1u);
  const Object& car = r->annotations.objects[0];
  EXPECT_EQ(car.id, 0);
  // Task frames 0, 2, 3 are source frames 10, 16, 19: at 10, 16 and 19 ms.
  ASSERT_EQ(car.keyframes.size(), 3u);
  EXPECT_EQ(car.keyframes[0].t_us, 10000);
  EXPECT_EQ(car.keyframes[1].t_us, 16000);
  EXPECT_TRUE(car.keyframes[1].occluded);
  EXPECT_EQ(car.keyframes[2].t_us, 19000);
  EXPECT_TRUE(car.keyframes[2].outside);
  ASSERT_EQ(r->annotations.cameras.size(), 1u);
  EXPECT_EQ(r->annotations.cameras[0].frame_times_us, (std::vector<int64_t>{10000, 13000, 16000, 19000, 22000}));
  std::string notes;
  for (const auto& n : r->notes) notes += n + "\n";
  EXPECT_NE(notes.find("1 <tag>, 1 points track, 1 polyline track, 1 skeleton track"), std::string::npos) << notes;
  EXPECT_NE(notes.find("source frame 10 + 3 k"), std::string::npos) << notes;
}

TEST(AnnotFormatsTest, YoloFolderTakesEachFramesSizeFromTheImageBesideIt) {
  // CVAT's / darknet's layout: obj.names, obj.data, train.txt, obj_train_data/N.txt + N.jpg.
  const std::string dir = test::ScratchDir("annot_formats") + "/yolo_images";
  std::filesystem::create_directories(dir + "/obj_train_data");
  WriteText(dir + "/obj.names", "car\nperson\n");
  WriteText(dir + "/obj.data", "classes = 2\ntrain = data/train.txt\nnames = data/obj.names\nbackup = backup/\n");
  WriteText(dir + "/train.txt", "data/obj_train_data/1.jpg\ndata/obj_train_data/2.jpg\n");
  WriteText(dir + "/obj_train_data/1.txt", "0 0.5 0.5 0.25 0.5\n");
  WriteText(dir + "/obj_train_data/2.txt", "1 0.25 0.75 0.1 0.2\n");
  ASSERT_TRUE(cv::imwrite(dir + "/obj_train_data/1.jpg", cv::Mat(480, 640, CV_8UC3, cv::Scalar(40, 40, 40))));
  ASSERT_TRUE(cv::imwrite(dir + "/obj_train_data/2.jpg", cv::Mat(480, 640, CV_8UC3, cv::Scalar(40, 40, 40))));
  std::vector<std::string> notes;
  const Annotations a = Import(dir, &notes);
  ASSERT_EQ(a.cameras.size(), 1u);
  EXPECT_EQ(a.cameras[0].width, 640);
  EXPECT_EQ(a.cameras[0].height, 480);
  ASSERT_EQ(a.objects.size(), 2u);
  const auto car = StateAt(a.objects[0], a.objects[0].keyframes[0].t_us);
  ASSERT_TRUE(car);
  EXPECT_DOUBLE_EQ(car->box.x, 240);  // (0.5 - 0.125) * 640
  EXPECT_DOUBLE_EQ(car->box.y, 120);  // (0.5 - 0.25) * 480
  EXPECT_DOUBLE_EQ(car->box.w, 160);
  EXPECT_DOUBLE_EQ(car->box.h, 240);
  std::string all;
  for (const auto& n : notes) all += n + "\n";
  EXPECT_NE(all.find("image size 640x480 from the images beside the labels"), std::string::npos) << all;
  // Without the images (and without frames.json or --width), the size is asked for, naming the file.
  std::filesystem::remove(dir + "/obj_train_data/1.jpg");
  std::filesystem::remove(dir + "/obj_train_data/2.jpg");
  auto r = ImportAnnotations(dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no image beside it"), std::string::npos) << r.status().message();
}

TEST(AnnotFormatsTest, ObjectsOnTwoCamerasNeedAChoiceForFrameFormats) {
  Annotations a = kSet;
  a.cameras.push_back({"rgb", 640, 480, {0, 50000}});
  Object o = a.objects[2];
  o.id = 20;
  o.camera = "rgb";
  a.objects.push_back(o);
  auto r = ExportAnnotations(a, Scratch("two.json"), Format::kCoco);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("choose it with --camera"), std::string::npos);
  ExportOptions opt;
  opt.camera = "rgb";
  auto ok = ExportAnnotations(a, Scratch("rgb.json"), Format::kCoco, opt);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->front(), "4 object(s) on other cameras not written");
  Annotations back = Import(Scratch("rgb.json"));
  ASSERT_EQ(back.objects.size(), 1u);
  EXPECT_EQ(back.objects[0].camera, "rgb");
}

TEST(AnnotFormatsTest, MalformedFilesNameTheLineOrElement) {
  struct Case {
    std::string name, text, message;
  };
  const std::vector<Case> cases = {
      {"bad.xml", "<annotations>\n<track id=\"1\" label=\"car\">\n<box frame=\"0\" xtl=\"a\"/>\n</track>\n</annotations>\n",
       "bad.xml:3: <box>: track 1, frame 0: 'xtl' is missing or not a number"},
      {"broken.xml", "<annotations>\n<track>\n</annotations>\n", "broken.xml:2: not valid XML (Error=XML_ERROR_MISMATCHED_ELEMENT"},
      {"coco_bad.json",
       "{\"images\": [{\"id\": 1}], \"categories\": [{\"id\": 1, \"name\": \"car\"}], \"annotations\": "
       "[{\"image_id\": 1, \"category_id\": 1, \"bbox\": [1, 2, 3]}]}",
       "coco_bad.json: annotations[0].bbox: expected 4 numbers [x, y, w, h]"},
      {"coco_img.json",
       "{\"images\": [{\"id\": 1}], \"categories\": [{\"id\": 1, \"name\": \"car\"}], \"annotations\": "
       "[{\"image_id\": 2, \"category_id\": 1, \"bbox\": [1, 2, 3, 4]}]}",
       "coco_img.json: annotations[0].image_id: image 2 is not in images"},
      {"syntax.json", "{\"format\": \"saccade-annotations\",\n \"version\": 1,\n \"objects\": [}\n", "syntax.json:3:"},
      {"own.json",
       "{\"format\": \"saccade-annotations\", \"version\": 1, \"labels\": [{\"name\": \"car\"}], \"objects\": "
       "[{\"id\": 1, \"label\": \"car\", \"keyframes\": [{\"t_us\": 0, \"box\": [0, 0, 5]}]}]}",
       "own.json: objects[0].keyframes[0].box: expected 4 numbers [x, y, w, h]"},
      {"mot/gt/gt.txt", "1,1,10,10,5,5,1,1,1\n2,1,10,x,5,5,1,1,1\n", "mot/gt/gt.txt:2: expected 'frame, id"},
      // A damaged frame number must not size the frame list (a fuzzer's 2 GiB allocation).
      {"mot_far/gt/gt.txt", "268435456,1,10,10,5,5,1,1,1\n", "a frame number of 268435456 is beyond 10000000 frames"},
      // Numbers beyond the integers' range are refused before any cast (UBSan: float-cast-overflow).
      {"mot_huge/gt/gt.txt", "1e30,1,10,10,5,5,1,1,1\n", "frame 1e+30 is not a whole number from 1"},
      {"mot_class/gt/gt.txt", "1,1,10,10,5,5,1,1e30,1\n", "class 1e+30 is not a whole number from 1"},
      // Times and ids far out (a float column of 1e30 reads as the end of int64) are
      // refused by name, after interpolation and id numbering handled them without overflow.
      {"far_times.csv",
       "t_us,track_id,class,x,y,w,h,score,camera\n-4611686018427387904,4,car,10,10,20,20,1,event\n"
       "4611686018427387904,4,car,30,10,20,20,1,event\n",
       "the time is beyond +-9007199254740992 us"},
      {"far_ids.csv",
       "t_us,track_id,class,x,y,w,h,score,camera\n0,4611686018427387904,car,10,10,20,20,1,event\n"
       "100,4611686018427387904,car,30,10,20,20,1,event\n100,-1,car,30,10,20,20,1,event\n",
       "object 4611686018427387904: the id is beyond +-9007199254740992"},
      {"int64_times.csv", "t_us,track_id,class,x,y,w,h,score\n1e30,4,car,10,10,20,20,1\n",
       "int64_times.csv: line 2: time 1e+30 us is outside the int64 range"},
      {"yolo/obj.names", "car\n", ""},
      {"yolo/obj_train_data/frame_000000.txt", "0 0.5 0.5 0.1\n", ""},
      {"yolo/frames.json", "{\"camera\": \"event\", \"width\": 100, \"height\": 100, \"frame_times_us\": [0]}", ""},
  };
  for (const auto& c : cases) WriteText(Scratch("bad/" + c.name), c.text);
  for (const auto& c : cases) {
    if (c.message.empty()) continue;
    auto r = ImportAnnotations(Scratch("bad/" + c.name));
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_NE(r.status().message().find(c.message), std::string::npos) << r.status().message();
  }
  auto y = ImportAnnotations(Scratch("bad/yolo"));
  ASSERT_FALSE(y.ok());
  EXPECT_NE(y.status().message().find("frame_000000.txt:1: expected 'class cx cy w h' (5 numbers)"), std::string::npos)
      << y.status().message();
  // A file that parses but breaks the model's rules is refused too.
  WriteText(Scratch("bad/order.json"),
            "{\"format\": \"saccade-annotations\", \"version\": 1, \"labels\": [{\"name\": \"car\"}], \"objects\": "
            "[{\"id\": 1, \"label\": \"car\", \"keyframes\": [{\"t_us\": 5, \"box\": [0, 0, 5, 5]}, {\"t_us\": 5, "
            "\"box\": [0, 0, 5, 5]}]}]}");
  auto o = ImportAnnotations(Scratch("bad/order.json"));
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.status().message().find("keyframe times are not strictly increasing"), std::string::npos);
  EXPECT_EQ(DetectFormat(Scratch("nothing.txt")).status().code(), StatusCode::kNotFound);
}

// Found by fuzz-annot: a label that is not UTF-8 made the JSON writer throw.
// Text that JSON and XML cannot carry is refused when read, naming it.
TEST(AnnotFormatsTest, TextThatIsNotUtf8IsRefusedOnImport) {
  const std::string csv = Scratch("latin1.csv");
  WriteText(csv, "t_us,track_id,class,x,y,w,h,score,camera\n0,3,caf\xe9,1,2,3,4,1,event\n");
  auto r = ImportAnnotations(csv);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kBadInput);
  EXPECT_NE(r.status().message().find("the name is not valid UTF-8"), std::string::npos) << r.status().message();
}

TEST(AnnotFormatsTest, StatsAreDeterministic) {
  const std::string s = AnnotationStats(kSet);
  EXPECT_EQ(s,
            "label                 objects   tracks   shapes  keyframes    boxes\n"
            "car                         2        1        1          6       26\n"
            "person                      2        1        1          5       27\n"
            "total                       4        2        2         11       53\n"
            "camera event: 30 frames\n");
  Annotations shuffled = kSet;
  std::reverse(shuffled.objects.begin(), shuffled.objects.end());
  EXPECT_EQ(AnnotationStats(shuffled), s);
}

}  // namespace
}  // namespace saccade::annot
