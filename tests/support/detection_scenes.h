// A detection scene with an exact answer: a hollow square (its left and right
// edges firing every step) crossing a static camera at constant speed, over
// uniform background activity, with its GT box every millisecond.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/event.h"
#include "engine/io/boxes.h"

namespace saccade::test {

struct CrossingSquare {
  int width = 346, height = 260;
  int size = 20;                      // px
  int y0 = 120;                       // top row
  double x_start = 40;                // left column when it appears
  double speed_px_ms = 3;
  int64_t t_begin_us = 30000, t_end_us = 90000;  // in view
  int64_t duration_us = 120000;
  int64_t step_us = 100;              // the edges fire every step
  int64_t noise_every_us = 500;       // one background event per this
  uint32_t seed = 1;
};

// Left column of the square at t (while it is in view).
double SquareX(const CrossingSquare& s, int64_t t_us);
void MakeCrossingSquare(const CrossingSquare& s, std::vector<Event>* events, std::vector<io::Box>* gt);

// The scene as a session in `dir` (events.h5, boxes.csv, session.saccade);
// `extra` is added to the session's JSON object (e.g. "\"annotations\": \"a.json\"").
// Returns the session's path.
std::string WriteCrossingSquareSession(const std::string& dir, const CrossingSquare& s, const std::string& extra = "");

}  // namespace saccade::test
