#include "tests/support/detection_scenes.h"

#include <cmath>
#include <fstream>

#include "engine/io/writers.h"

namespace saccade::test {

double SquareX(const CrossingSquare& s, int64_t t) {
  return s.x_start + s.speed_px_ms * static_cast<double>(t - s.t_begin_us) / 1000.0;
}

void MakeCrossingSquare(const CrossingSquare& s, std::vector<Event>* ev, std::vector<io::Box>* gt) {
  ev->clear();
  gt->clear();
  uint32_t rng = s.seed;
  auto next = [&rng] { return rng = rng * 1664525u + 1013904223u; };
  for (int64_t t = 0; t < s.duration_us; t += s.step_us) {
    if (s.noise_every_us > 0 && t % s.noise_every_us == 0)
      ev->emplace_back(t, static_cast<uint16_t>(next() % static_cast<uint32_t>(s.width)),
                       static_cast<uint16_t>(next() % static_cast<uint32_t>(s.height)), 1);
    if (t < s.t_begin_us || t >= s.t_end_us) continue;
    const int x0 = static_cast<int>(std::floor(SquareX(s, t)));
    for (int y = s.y0; y < s.y0 + s.size; ++y) {
      if (x0 >= 0 && x0 < s.width) ev->emplace_back(t, static_cast<uint16_t>(x0), static_cast<uint16_t>(y), 1);
      if (x0 + s.size - 1 >= 0 && x0 + s.size - 1 < s.width)
        ev->emplace_back(t, static_cast<uint16_t>(x0 + s.size - 1), static_cast<uint16_t>(y), 0);
    }
    if (t % 1000 == 0) {
      io::Box b;
      b.t_us = t, b.track_id = 1, b.label = "ball", b.camera = "event";
      b.x = x0, b.y = s.y0, b.w = s.size, b.h = s.size;
      gt->push_back(b);
    }
  }
}

std::string WriteCrossingSquareSession(const std::string& dir, const CrossingSquare& sq, const std::string& extra) {
  std::vector<Event> ev;
  std::vector<io::Box> gt;
  MakeCrossingSquare(sq, &ev, &gt);
  io::WriteInput in;
  in.events = EventSpan(ev.data(), ev.size());
  in.width = sq.width, in.height = sq.height;
  if (!io::WriteHdf5(dir + "/events.h5", in).ok() || !io::WriteBoxesCsv(dir + "/boxes.csv", gt).ok()) return "";
  std::ofstream(dir + "/session.saccade") << R"({"saccade_session": 1, "sources": {"events": "events.h5"}, "gt": {"boxes": "boxes.csv"})"
                                          << (extra.empty() ? "" : ", " + extra) << "}";
  return dir + "/session.saccade";
}

}  // namespace saccade::test
