#include "engine/annot/document.h"

#include <algorithm>

namespace saccade::annot {

void ApplyAfter(const Command& c, Annotations* a) {
  for (const auto& e : c.edits) {
    auto it = std::find_if(a->objects.begin(), a->objects.end(), [&](const Object& o) { return o.id == e.id; });
    if (e.after) {
      if (it != a->objects.end()) {
        *it = *e.after;
      } else {
        // Keep objects ordered by id, so a replayed document equals the original.
        auto pos = std::lower_bound(a->objects.begin(), a->objects.end(), e.id,
                                    [](const Object& o, int64_t id) { return o.id < id; });
        a->objects.insert(pos, *e.after);
      }
    } else if (it != a->objects.end()) {
      a->objects.erase(it);
    }
  }
  if (c.labels_after) a->labels = *c.labels_after;
  if (c.cameras_after) a->cameras = *c.cameras_after;
}

Command Document::Inverse(const Command& c) {
  Command inv;
  inv.name = c.name;
  for (auto it = c.edits.rbegin(); it != c.edits.rend(); ++it) inv.edits.push_back({it->id, it->after, it->before});
  inv.labels_before = c.labels_after;
  inv.labels_after = c.labels_before;
  inv.cameras_before = c.cameras_after;
  inv.cameras_after = c.cameras_before;
  return inv;
}

void Document::run(const Command& c) {
  ApplyAfter(c, &a_);
  ++revision_;
  if (on_change) on_change(c);
}

bool Document::apply(Command c) {
  // Fill in "before" from the document and drop edits that change nothing.
  std::vector<ObjectEdit> kept;
  for (auto& e : c.edits) {
    const Object* cur = a_.object(e.id);
    e.before = cur ? std::optional<Object>(*cur) : std::nullopt;
    if (!(e.before == e.after)) kept.push_back(std::move(e));
  }
  c.edits = std::move(kept);
  if (c.labels_after) {
    c.labels_before = a_.labels;
    if (*c.labels_after == a_.labels) c.labels_before = c.labels_after = std::nullopt;
  }
  if (c.cameras_after) {
    c.cameras_before = a_.cameras;
    if (*c.cameras_after == a_.cameras) c.cameras_before = c.cameras_after = std::nullopt;
  }
  if (c.empty()) return false;
  run(c);
  undo_.push_back(std::move(c));
  redo_.clear();
  return true;
}

bool Document::undo() {
  if (undo_.empty()) return false;
  Command c = std::move(undo_.back());
  undo_.pop_back();
  run(Inverse(c));
  redo_.push_back(std::move(c));
  return true;
}

bool Document::redo() {
  if (redo_.empty()) return false;
  Command c = std::move(redo_.back());
  redo_.pop_back();
  run(c);
  undo_.push_back(std::move(c));
  return true;
}

bool Document::replace_all(const Annotations& a, const std::string& name) {
  Command c;
  c.name = name;
  for (const auto& o : a_.objects)
    if (!a.object(o.id)) c.edits.push_back({o.id, std::nullopt, std::nullopt});
  for (const auto& o : a.objects) c.edits.push_back({o.id, std::nullopt, o});
  c.labels_after = a.labels;
  c.cameras_after = a.cameras;
  return apply(std::move(c));
}

bool Document::put(const Object& after, const std::string& name) {
  Command c;
  c.name = name;
  c.edits.push_back({after.id, std::nullopt, after});
  return apply(std::move(c));
}

bool Document::remove(int64_t id, const std::string& name) {
  Command c;
  c.name = name;
  c.edits.push_back({id, std::nullopt, std::nullopt});
  return apply(std::move(c));
}

bool Document::set_labels(const std::vector<Label>& labels, const std::string& name) {
  Command c;
  c.name = name;
  c.labels_after = labels;
  return apply(std::move(c));
}

bool Document::set_cameras(const std::vector<CameraInfo>& cameras, const std::string& name) {
  Command c;
  c.name = name;
  c.cameras_after = cameras;
  return apply(std::move(c));
}

void Document::reset(Annotations a, bool saved) {
  a_ = std::move(a);
  std::sort(a_.objects.begin(), a_.objects.end(), [](const Object& x, const Object& y) { return x.id < y.id; });
  undo_.clear();
  redo_.clear();
  ++revision_;
  saved_revision_ = saved ? revision_ : revision_ - 1;
}

}  // namespace saccade::annot
