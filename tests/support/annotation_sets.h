// Synthetic annotation sets with exact content, for the format round trips,
// the CLI and the GUI tests: tracks with keyframes, an outside interval,
// mutable and immutable attributes, occlusion, and single-frame shapes.
#pragma once

#include <cstdint>

#include "engine/annot/annotation.h"

namespace saccade::test {

inline constexpr int64_t kAnnotFramePeriodUs = 33333;

// Camera "event", 346 x 260, 30 frames 33 333 us apart. Labels "car" (color:
// immutable select red/blue; moving: mutable checkbox) and "person" (pose:
// mutable select standing/walking; tag: immutable text). Objects:
//  3  car track: keyframes on frames 0, 5 (occluded), outside on 10, back on 15, 20, then to the end;
//  7  person track: frames 2, 12, 25, outside on 28;
//  9  car shape on frame 7;
//  11 person shape on frame 29.
annot::Annotations SyntheticAnnotations();

// Frame k's time in SyntheticAnnotations().
inline int64_t AnnotFrame(int k) { return k * kAnnotFramePeriodUs; }

}  // namespace saccade::test
