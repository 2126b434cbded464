#include "engine/session/sequence.h"

#include <cmath>
#include <limits>

#include "engine/io/csv_table.h"

namespace saccade {

Result<std::unique_ptr<Sequence>> LoadSequence(const std::string& path, const io::OpenOptions& options,
                                               const Progress& progress) {
  auto seq = std::make_unique<Sequence>();
  seq->path = path;
  if (IsSessionFile(path)) {
    auto s = ReadSessionFile(path);
    if (!s.ok()) return s.status();
    seq->session = *s;
  }
  auto rec = io::OpenRecording(path, options, progress.sub(0, 0.9));
  if (!rec.ok()) return rec.status();
  seq->events = std::move(rec).value();
  if (seq->session) {
    const SessionFile& s = *seq->session;
    if (const std::string f = s.source("frames"); !f.empty()) {
      auto frames = io::OpenFrames(f);
      if (!frames.ok()) return frames.status();
      seq->frames = std::move(frames).value();
    }
    if (auto it = s.gt.find("boxes"); it != s.gt.end()) {
      auto boxes = io::ReadBoxes(s.resolve(it->second));
      if (!boxes.ok()) return boxes.status();
      seq->gt_boxes = std::move(boxes).value();
    }
    if (auto it = s.gt.find("ttc"); it != s.gt.end()) {
      auto table = io::CsvTable::Read(s.resolve(it->second));
      if (!table.ok()) return table.status();
      auto tc = table->require({"t_us"});
      auto vc = table->require({"ttc_s"});
      if (!tc.ok()) return tc.status();
      if (!vc.ok()) return vc.status();
      for (size_t r = 0; r < table->rows(); ++r) {
        auto t = table->number(r, *tc);
        if (!t.ok()) return t.status();
        const std::string& v = table->text(r, *vc);
        double ttc = std::numeric_limits<double>::infinity();
        if (v != "inf") {
          auto n = table->number(r, *vc);
          if (!n.ok()) return n.status();
          ttc = *n;
        }
        seq->gt_ttc_t_us.push_back(static_cast<int64_t>(std::llround(*t)));
        seq->gt_ttc_s.push_back(ttc);
      }
    }
    if (!s.rig.empty()) {
      auto rig = ReadRigJson(s.resolve(s.rig));
      if (!rig.ok()) return rig.status();
      seq->rig = *rig;
    }
  }
  progress.report(1.0, "loaded");
  return seq;
}

}  // namespace saccade
