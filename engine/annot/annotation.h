// Bounding-box annotations of event and RGB sequences: a label set with
// attributes, and objects that are either single-frame shapes or tracks of
// keyframes at microsecond times, linearly interpolated between keyframes the
// way CVAT's track mode does it (an outside keyframe ends or pauses a track).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::annot {

// CVAT's input types.
enum class AttrType { kSelect, kRadio, kCheckbox, kNumber, kText };
const char* AttrTypeName(AttrType t);  // "select", "radio", "checkbox", "number", "text"
std::optional<AttrType> ParseAttrType(const std::string& name);

struct AttributeSpec {
  std::string name;
  AttrType type = AttrType::kText;
  bool is_mutable = false;          // per keyframe (true) or per object (false)
  std::vector<std::string> values;  // select/radio: the choices; number: min, max, step
  std::string default_value;
  bool operator==(const AttributeSpec& o) const;
};

struct Label {
  std::string name;
  std::string color;  // "#rrggbb"
  std::vector<AttributeSpec> attributes;
  const AttributeSpec* attribute(const std::string& name) const;
  bool operator==(const Label& o) const;
};

using AttributeValues = std::map<std::string, std::string>;

struct Rect {
  double x = 0, y = 0, w = 0, h = 0;  // top-left corner and size, pixels
  bool operator==(const Rect& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
};

struct Keyframe {
  int64_t t_us = 0;
  Rect box;
  bool outside = false;      // the object is not visible from here to the next keyframe
  bool occluded = false;
  AttributeValues attributes = {};  // the mutable ones
  bool operator==(const Keyframe& o) const;
};

enum class ObjectKind { kShape, kTrack };

struct Object {
  int64_t id = 0;
  std::string label;
  std::string camera = "event";  // "event" or "rgb"
  ObjectKind kind = ObjectKind::kTrack;
  std::vector<Keyframe> keyframes;  // strictly increasing t_us; a shape has exactly one
  AttributeValues attributes;       // the immutable ones
  bool locked = false;
  bool hidden = false;
  int z_order = 0;
  std::string source = "manual";  // "manual", "auto" (accepted detections), "imported"
  bool operator==(const Object& o) const;
};

// A camera's image size and the times of its frames (RGB exposures, or the
// event-frame times the annotator chose); the frame formats number frames by it.
struct CameraInfo {
  std::string name;
  int width = 0, height = 0;
  std::vector<int64_t> frame_times_us;
  bool operator==(const CameraInfo& o) const;
};

struct Annotations {
  std::vector<Label> labels;
  std::vector<CameraInfo> cameras;
  std::vector<Object> objects;

  const Label* label(const std::string& name) const;
  int label_index(const std::string& name) const;  // -1: unknown
  const CameraInfo* camera(const std::string& name) const;
  CameraInfo* camera(const std::string& name);
  const Object* object(int64_t id) const;
  int64_t next_id() const;  // one more than the largest id (1 when empty)
  bool operator==(const Annotations& o) const;
};

// What an object looks like at one time.
struct BoxState {
  Rect box;
  bool occluded = false;
  bool keyframe = false;      // t is one of the object's keyframes
  AttributeValues attributes;  // immutable and mutable together
};

// A shape is visible only within `shape_tolerance_us` of its time. A track is
// visible from its first keyframe on, except after an outside keyframe until
// the next one; between two visible keyframes its box moves linearly, before
// an outside keyframe (or after the last one) it holds. Occlusion and mutable
// attributes come from the keyframe at or before t.
std::optional<BoxState> StateAt(const Object& obj, int64_t t_us, int64_t shape_tolerance_us = 0);

// Keyframe edits, as pure functions (the document wraps them in undoable commands).
// Inserts or replaces the keyframe at kf.t_us, keeping the order.
void SetKeyframe(Object* obj, const Keyframe& kf);
// Sets the box at t: a keyframe with the state at t (or the nearest earlier one).
void SetBoxAt(Object* obj, int64_t t_us, const Rect& box);
// Marks the object outside (or visible again) from t on, as a keyframe at t.
void SetOutsideAt(Object* obj, int64_t t_us, bool outside);
bool RemoveKeyframeAt(Object* obj, int64_t t_us);
// Removes keyframes that interpolation reproduces exactly (to `eps` px): used
// when a format stores a box on every frame and no keyframe flags.
void RemoveRedundantKeyframes(Object* obj, double eps = 1e-6);

// The first keyframe time after / before t (nullopt: none).
std::optional<int64_t> NextKeyframe(const Object& obj, int64_t t_us);
std::optional<int64_t> PreviousKeyframe(const Object& obj, int64_t t_us);

bool IsValidUtf8(const std::string& s);

// The largest time (either sign) an annotation may carry: 2^53 us, about 285 years,
// so epoch times fit and every time is exact as a double.
constexpr int64_t kMaxTimeUs = int64_t{1} << 53;
// The same bound on object ids: JSON readers that hold numbers as doubles keep them exact.
constexpr int64_t kMaxObjectId = int64_t{1} << 53;

// Problems that make annotations unusable (text that is not UTF-8 first), each with where it is
// ("object 3, keyframe 2 (t 66666 us): ...").
std::vector<std::string> Validate(const Annotations& a);
// Validate() as a Status (the first few problems in the message).
Status CheckValid(const Annotations& a, const std::string& where);

// The time intervals [begin, end) in which `obj` is visible, up to `end_us`
// (a shape: its time +- shape_tolerance_us).
std::vector<std::pair<int64_t, int64_t>> VisibleIntervals(const Object& obj, int64_t end_us,
                                                          int64_t shape_tolerance_us = 0);
// The union of VisibleIntervals over the objects of `camera`, sorted and merged.
std::vector<std::pair<int64_t, int64_t>> CoveredIntervals(const Annotations& a, const std::string& camera,
                                                          int64_t end_us, int64_t shape_tolerance_us = 0);

// Fraction of the given frame times at which any object of `camera` is
// visible (the annotation progress bar).
double AnnotatedFraction(const Annotations& a, const std::string& camera, const std::vector<int64_t>& frames_us);

// A default colour for the i-th label (a palette that stays distinguishable).
std::string DefaultLabelColor(size_t i);

}  // namespace saccade::annot
