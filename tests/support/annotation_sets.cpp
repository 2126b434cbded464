#include "tests/support/annotation_sets.h"

namespace saccade::test {

using namespace annot;

Annotations SyntheticAnnotations() {
  Annotations a;
  Label car{"car", DefaultLabelColor(0), {}};
  car.attributes.push_back({"color", AttrType::kSelect, false, {"red", "blue"}, "red"});
  car.attributes.push_back({"moving", AttrType::kCheckbox, true, {}, "false"});
  Label person{"person", DefaultLabelColor(1), {}};
  person.attributes.push_back({"pose", AttrType::kSelect, true, {"standing", "walking"}, "standing"});
  person.attributes.push_back({"tag", AttrType::kText, false, {}, ""});
  a.labels = {car, person};
  CameraInfo cam{"event", 346, 260, {}};
  for (int k = 0; k < 30; ++k) cam.frame_times_us.push_back(AnnotFrame(k));
  a.cameras = {cam};

  Object c;
  c.id = 3;
  c.label = "car";
  c.attributes = {{"color", "red"}};
  c.keyframes.push_back({AnnotFrame(0), {10, 20, 40, 30}, false, false, {{"moving", "true"}}});
  c.keyframes.push_back({AnnotFrame(5), {30, 25, 44, 32}, false, true, {{"moving", "false"}}});
  SetOutsideAt(&c, AnnotFrame(10), true);
  c.keyframes.push_back({AnnotFrame(15), {60, 40, 40, 30}, false, false, {{"moving", "true"}}});
  c.keyframes.push_back({AnnotFrame(20), {70, 50, 42, 31}, false, false, {{"moving", "true"}}});

  Object p;
  p.id = 7;
  p.label = "person";
  p.attributes = {{"tag", "p-7"}};
  p.keyframes.push_back({AnnotFrame(2), {100, 100, 20, 50}, false, false, {{"pose", "standing"}}});
  p.keyframes.push_back({AnnotFrame(12), {120, 104, 22, 52}, false, false, {{"pose", "walking"}}});
  p.keyframes.push_back({AnnotFrame(25), {150, 110, 24, 54}, false, false, {{"pose", "walking"}}});
  SetOutsideAt(&p, AnnotFrame(28), true);

  Object s1;
  s1.id = 9;
  s1.label = "car";
  s1.kind = ObjectKind::kShape;
  s1.attributes = {{"color", "blue"}};
  s1.keyframes.push_back({AnnotFrame(7), {200, 150, 50, 40}, false, false, {{"moving", "false"}}});

  Object s2;
  s2.id = 11;
  s2.label = "person";
  s2.kind = ObjectKind::kShape;
  s2.attributes = {{"tag", "p-11"}};
  s2.keyframes.push_back({AnnotFrame(29), {300, 200, 30, 50}, false, false, {{"pose", "standing"}}});

  a.objects = {c, p, s1, s2};
  return a;
}

}  // namespace saccade::test
