#include "app/gui/annotation_controller.h"

#include <QColor>
#include <QFileInfo>
#include <QMessageBox>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>

#include "engine/annot/cross_camera.h"
#include "engine/annot/saccade_json.h"
#include "engine/core/log.h"
#include "engine/session/sequence.h"

namespace saccade::app {

using annot::Object;
using annot::ObjectKind;
using annot::Rect;

namespace {

constexpr int64_t kEventStepUs = 33333;  // the event camera's "frame" for stepping and propagating

QString Q(const std::string& s) { return QString::fromStdString(s); }

}  // namespace

AnnotationController::AnnotationController(QWidget* dialog_parent, QObject* parent)
    : QObject(parent), dialog_parent_(dialog_parent), sync_timer_(new QTimer(this)) {
  // Every command goes to the journal as it is made; the timer puts it on disk.
  doc_.on_change = [this](const annot::Command& c) {
    if (!journal_.open()) return;
    const Status st = journal_.append(c);
    if (!st.ok()) emit status("Autosave failed: " + Q(st.message()));
  };
  sync_timer_->setInterval(500);
  connect(sync_timer_, &QTimer::timeout, this, &AnnotationController::sync_journal);
  sync_timer_->start();
}

AnnotationController::~AnnotationController() {
  // Unsaved edits stay in the journal (synced by its destructor), to be offered at the next start.
  if (!doc_.modified()) journal_.discard();
}

void AnnotationController::discard_changes() {
  journal_.discard();
  doc_.mark_saved();
}

void AnnotationController::sync_journal() {
  const Status st = journal_.sync();
  if (!st.ok()) emit status("Autosave failed: " + Q(st.message()));
}

bool AnnotationController::ask(const QString& title, const QString& text) const {
  if (!interactive_) return false;
  return QMessageBox::question(dialog_parent_, title, text, QMessageBox::Yes | QMessageBox::No, QMessageBox::Yes) ==
         QMessageBox::Yes;
}

void AnnotationController::set_sequence(std::shared_ptr<Sequence> seq) {
  if (doc_.modified() && interactive_ &&
      ask("Unsaved annotations", "Save the annotations of " + path_ + " before opening another sequence?"))
    (void)save();
  if (!doc_.modified()) journal_.discard();
  seq_ = std::move(seq);
  selected_.reset();
  QString path;
  if (seq_->session && !seq_->session->annotations.empty())
    path = Q(seq_->session->resolve(seq_->session->annotations));
  else
    path = Q(seq_->path) + ".annotations.json";
  write_root_ = seq_->session ? Q(seq_->session->folder) : QFileInfo(Q(seq_->path)).absolutePath();
  open_file(path);
}

namespace {

// True if `path` is inside `folder` (both made absolute, links resolved as far as they exist).
bool Inside(const QString& path, const QString& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path.toStdString()), ec);
  const fs::path f = fs::weakly_canonical(fs::absolute(folder.toStdString()), ec);
  if (ec) return false;
  const fs::path rel = p.lexically_relative(f);
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

void AnnotationController::open_file(const QString& path) {
  path_ = path;
  may_write_ = !write_root_.isEmpty() && Inside(path, write_root_);
  if (!may_write_)
    LogWarn("{}: outside {}: read, but not written until Save as chooses where", path.toStdString(),
            write_root_.toStdString());
  recovered_ = 0;
  const std::string p = path.toStdString();
  annot::Annotations a;
  auto st = annot::StampOf(p);
  stamp_ = st.ok() ? *st : annot::DiskStamp{};
  if (stamp_.exists) {
    auto loaded = annot::ReadSaccadeJson(p);
    if (!loaded.ok()) {
      // Never overwrite a file we could not read: work on without a file until "Save as".
      LogError("{}", loaded.status().message());
      emit status("Could not read the annotations: " + Q(loaded.status().message()) + " (use Save as)");
      path_.clear();
    } else {
      a = std::move(loaded).value();
    }
  }
  if (a.labels.empty()) {
    std::set<std::string> classes;
    for (const auto& b : seq_->gt_boxes)
      if (!b.label.empty()) classes.insert(b.label);
    if (classes.empty()) classes = {"car", "person", "object"};
    for (const auto& c : classes) a.labels.push_back({c, annot::DefaultLabelColor(a.labels.size()), {}});
  }
  // Image sizes and RGB frame times come from the sequence where the file has none.
  const auto& info = seq_->events->info;
  if (!a.camera("event")) a.cameras.push_back({"event", 0, 0, {}});
  a.camera("event")->width = a.camera("event")->width > 0 ? a.camera("event")->width : info.width;
  a.camera("event")->height = a.camera("event")->height > 0 ? a.camera("event")->height : info.height;
  if (seq_->frames && seq_->frames->size() > 0) {
    if (!a.camera("rgb")) a.cameras.push_back({"rgb", 0, 0, {}});
    annot::CameraInfo* rgb = a.camera("rgb");
    if (rgb->width <= 0 || rgb->height <= 0) {
      auto img = seq_->frames->read(0);
      rgb->width = img.ok() ? img->cols : 0;
      rgb->height = img.ok() ? img->rows : 0;
    }
    if (rgb->frame_times_us.empty()) {
      const auto& ts = seq_->frames->timestamps();
      rgb->frame_times_us.assign(ts.begin(), ts.end());
    }
  }
  doc_.reset(a);
  label_ = 0;
  if (!path_.isEmpty() && annot::HasJournal(p)) {
    const bool recover = !interactive_ || ask("Recover annotations",
                                             "Saccade was not closed properly, and edits to " + path_ +
                                                 " were not saved. Recover them?");
    if (recover) {
      auto r = annot::RecoverJournal(p);
      if (r.ok()) {
        doc_.reset(r->annotations, /*saved=*/false);
        recovered_ = r->commands;
        emit status(QString("Recovered %1 unsaved edit(s) of %2").arg(r->commands).arg(path_));
        LogInfo("recovered {} unsaved edit(s) of {}", r->commands, p);
      } else {
        // Kept aside, not lost: the user can look at it (where the workstation may write).
        const std::string aside = annot::JournalPathFor(p) + ".unrecovered";
        if (may_write_) std::rename(annot::JournalPathFor(p).c_str(), aside.c_str());
        LogError("{} (the journal was kept as {})", r.status().message(), aside);
        emit status("Could not recover: " + Q(r.status().message()));
      }
    }
  }
  start_journal();
  emit changed();
}

void AnnotationController::start_journal() {
  if (path_.isEmpty()) return;
  if (!may_write_) {
    emit status("Autosave is off: " + path_ + " is outside " + write_root_ + "; use Save as to choose where edits go");
    return;
  }
  const Status st = journal_.start(annot::JournalPathFor(path_.toStdString()), stamp_);
  if (!st.ok()) {
    emit status("Autosave is off: " + Q(st.message()));
    return;
  }
  if (doc_.modified()) {
    // Recovered edits are not in the saved file: the new journal starts with all of them.
    annot::Command c;
    c.name = "Recovered";
    for (const auto& o : doc_.annotations().objects) c.edits.push_back({o.id, std::nullopt, o});
    c.labels_after = doc_.annotations().labels;
    c.cameras_after = doc_.annotations().cameras;
    (void)journal_.append(c);
    sync_journal();
  }
}

void AnnotationController::set_time(int64_t t) {
  t_us_ = t;
  emit time_changed();  // not changed(): the list and the coverage do not depend on the playhead
}

void AnnotationController::set_frame_shift_us(int64_t us) {
  if (us == frame_shift_us_) return;
  frame_shift_us_ = us;
  emit time_changed();  // the RGB frame at the playhead may be another one
}

int64_t AnnotationController::time_for(const std::string& camera) const {
  if (camera == "rgb" && seq_ && seq_->frames && seq_->frames->size() > 0)
    return seq_->frames->timestamps()[seq_->frames->nearest(t_us_ - frame_shift_us_)];
  return t_us_;
}

int64_t AnnotationController::timeline_time(const std::string& camera, int64_t t_us) const {
  return camera == "rgb" ? t_us + frame_shift_us_ : t_us;
}

std::vector<int64_t> AnnotationController::step_times(const std::string& camera) const {
  if (camera == "rgb" && seq_ && seq_->frames) {
    const auto& ts = seq_->frames->timestamps();
    return {ts.begin(), ts.end()};
  }
  std::vector<int64_t> out;
  if (!seq_) return out;
  for (int64_t t = seq_->events->info.t_first_us; t <= seq_->events->info.t_last_us; t += kEventStepUs) out.push_back(t);
  return out;
}

int64_t AnnotationController::shape_tolerance(const std::string& camera) const {
  return camera == "rgb" ? 0 : 5000;  // RGB shapes sit on frames; event shapes show for +-5 ms
}

void AnnotationController::set_current_label(int index) {
  if (index < 0 || index >= static_cast<int>(doc_.annotations().labels.size())) return;
  label_ = index;
  emit changed();
}

QString AnnotationController::label_name(int index) const {
  const auto& l = doc_.annotations().labels;
  return index >= 0 && index < static_cast<int>(l.size()) ? Q(l[static_cast<size_t>(index)].name) : QString();
}

bool AnnotationController::add_label(const QString& name) {
  if (name.trimmed().isEmpty() || doc_.annotations().label(name.trimmed().toStdString())) return false;
  auto labels = doc_.annotations().labels;
  labels.push_back({name.trimmed().toStdString(), annot::DefaultLabelColor(labels.size()), {}});
  const bool ok = doc_.set_labels(labels, "Add label " + name.trimmed().toStdString());
  if (ok) label_ = static_cast<int>(labels.size()) - 1;
  emit changed();
  return ok;
}

void AnnotationController::select(std::optional<int64_t> id) {
  if (id && !doc_.annotations().object(*id)) id.reset();
  selected_ = id;
  emit changed();
}

const Object* AnnotationController::selected_object() const {
  return selected_ ? doc_.annotations().object(*selected_) : nullptr;
}

bool AnnotationController::put(const Object& o, const std::string& what) {
  const bool ok = doc_.put(o, what);
  if (ok) emit changed();
  return ok;
}

namespace {

// The box clipped to the camera's image (boxes never leave it).
Rect Clip(const annot::Annotations& a, const std::string& camera, Rect b) {
  if (b.w < 0) b.x += b.w, b.w = -b.w;
  if (b.h < 0) b.y += b.h, b.h = -b.h;
  const annot::CameraInfo* c = a.camera(camera);
  if (!c || c->width <= 0 || c->height <= 0) return b;
  const double x1 = std::clamp(b.x + b.w, 0.0, static_cast<double>(c->width));
  const double y1 = std::clamp(b.y + b.h, 0.0, static_cast<double>(c->height));
  b.x = std::clamp(b.x, 0.0, static_cast<double>(c->width));
  b.y = std::clamp(b.y, 0.0, static_cast<double>(c->height));
  b.w = x1 - b.x;
  b.h = y1 - b.y;
  return b;
}

// Default values of a label's attributes: the immutable ones for the object, the mutable for keyframes.
void Defaults(const annot::Label* l, annot::AttributeValues* immutable, annot::AttributeValues* mut) {
  if (!l) return;
  for (const auto& a : l->attributes) {
    std::string v = a.default_value;
    if (v.empty() && !a.values.empty() && a.type != annot::AttrType::kNumber) v = a.values.front();
    if (v.empty() && a.type == annot::AttrType::kCheckbox) v = "false";
    if (v.empty() && a.type == annot::AttrType::kNumber) v = a.values.empty() ? "0" : a.values.front();
    if (v.empty() && a.type != annot::AttrType::kText) continue;
    (a.is_mutable ? *mut : *immutable)[a.name] = v;
  }
}

}  // namespace

std::optional<int64_t> AnnotationController::add_box(const std::string& camera, const Rect& box, bool track) {
  const auto& a = doc_.annotations();
  if (a.labels.empty()) return std::nullopt;
  const Rect b = Clip(a, camera, box);
  if (b.w < 1 || b.h < 1) return std::nullopt;
  Object o;
  o.id = a.next_id();
  o.label = a.labels[static_cast<size_t>(std::clamp(label_, 0, static_cast<int>(a.labels.size()) - 1))].name;
  o.camera = camera;
  o.kind = track ? ObjectKind::kTrack : ObjectKind::kShape;
  annot::Keyframe k;
  k.t_us = time_for(camera);
  k.box = b;
  Defaults(a.label(o.label), &o.attributes, &k.attributes);
  o.keyframes.push_back(k);
  if (!put(o, "Draw " + o.label)) return std::nullopt;
  select(o.id);
  return o.id;
}

bool AnnotationController::set_box(int64_t id, const Rect& box) {
  const Object* cur = doc_.annotations().object(id);
  if (!cur || cur->locked) return false;
  Object o = *cur;
  const Rect b = Clip(doc_.annotations(), o.camera, box);
  if (b.w < 1 || b.h < 1) return false;
  annot::SetBoxAt(&o, time_for(o.camera), b);
  return put(o, "Move box");
}

bool AnnotationController::nudge(double dx, double dy) {
  const Object* o = selected_object();
  if (!o) return false;
  auto s = annot::StateAt(*o, time_for(o->camera), shape_tolerance(o->camera));
  if (!s) return false;
  Rect b = s->box;
  b.x += dx;
  b.y += dy;
  return set_box(o->id, b);
}

bool AnnotationController::toggle_keyframe() {
  const Object* cur = selected_object();
  if (!cur || cur->locked || cur->kind != ObjectKind::kTrack) return false;
  Object o = *cur;
  const int64_t t = time_for(o.camera);
  const bool is_key = std::any_of(o.keyframes.begin(), o.keyframes.end(), [t](const auto& k) { return k.t_us == t; });
  if (is_key) {
    if (o.keyframes.size() == 1) return false;  // a track keeps at least one keyframe
    annot::RemoveKeyframeAt(&o, t);
    if (o.keyframes.front().outside) return false;
    return put(o, "Remove keyframe");
  }
  auto s = annot::StateAt(o, t);
  if (!s) return false;
  annot::SetBoxAt(&o, t, s->box);
  return put(o, "Add keyframe");
}

bool AnnotationController::toggle_outside() {
  const Object* cur = selected_object();
  if (!cur || cur->locked || cur->kind != ObjectKind::kTrack) return false;
  Object o = *cur;
  const int64_t t = time_for(o.camera);
  if (t <= o.keyframes.front().t_us) return false;  // the first keyframe is visible by definition
  const bool visible = annot::StateAt(o, t).has_value();
  annot::SetOutsideAt(&o, t, visible);
  return put(o, visible ? "Outside" : "Back inside");
}

bool AnnotationController::toggle_occluded() {
  const Object* cur = selected_object();
  if (!cur || cur->locked) return false;
  Object o = *cur;
  const int64_t t = time_for(o.camera);
  if (o.kind == ObjectKind::kShape) {
    o.keyframes.front().occluded = !o.keyframes.front().occluded;
  } else {
    auto s = annot::StateAt(o, t);
    if (!s) return false;
    annot::SetBoxAt(&o, t, s->box);
    for (auto& k : o.keyframes)
      if (k.t_us == t) k.occluded = !s->occluded;
  }
  return put(o, "Occluded");
}

bool AnnotationController::toggle_lock() {
  const Object* cur = selected_object();
  if (!cur) return false;
  Object o = *cur;
  o.locked = !o.locked;
  return put(o, o.locked ? "Lock" : "Unlock");
}

bool AnnotationController::toggle_hide() {
  const Object* cur = selected_object();
  if (!cur) return false;
  Object o = *cur;
  o.hidden = !o.hidden;
  return put(o, o.hidden ? "Hide" : "Show");
}

bool AnnotationController::delete_selected() {
  const Object* cur = selected_object();
  if (!cur) return false;
  if (cur->locked) {
    emit status("The object is locked (L unlocks it)");
    return false;
  }
  const int64_t id = cur->id;
  const bool ok = doc_.remove(id, "Delete");
  selected_.reset();
  emit changed();
  return ok;
}

bool AnnotationController::set_label_of_selected(int index) {
  const Object* cur = selected_object();
  const auto& labels = doc_.annotations().labels;
  if (!cur || cur->locked || index < 0 || index >= static_cast<int>(labels.size())) return false;
  Object o = *cur;
  o.label = labels[static_cast<size_t>(index)].name;
  // The new label's attributes, at their defaults.
  o.attributes.clear();
  annot::AttributeValues mut;
  Defaults(&labels[static_cast<size_t>(index)], &o.attributes, &mut);
  for (auto& k : o.keyframes) k.attributes = mut;
  return put(o, "Change label to " + o.label);
}

bool AnnotationController::set_attribute_of_selected(const QString& name, const QString& value) {
  const Object* cur = selected_object();
  if (!cur || cur->locked) return false;
  const annot::Label* l = doc_.annotations().label(cur->label);
  const annot::AttributeSpec* spec = l ? l->attribute(name.toStdString()) : nullptr;
  if (!spec) return false;
  Object o = *cur;
  if (!spec->is_mutable || o.kind == ObjectKind::kShape) {
    (spec->is_mutable ? o.keyframes.front().attributes : o.attributes)[spec->name] = value.toStdString();
  } else {
    const int64_t t = time_for(o.camera);
    auto s = annot::StateAt(o, t);
    if (!s) return false;
    annot::SetBoxAt(&o, t, s->box);
    for (auto& k : o.keyframes)
      if (k.t_us == t) k.attributes[spec->name] = value.toStdString();
  }
  return put(o, "Set " + spec->name);
}

bool AnnotationController::propagate(int frames) {
  const Object* cur = selected_object();
  if (!cur || frames <= 0) return false;
  const int64_t t = time_for(cur->camera);
  auto s = annot::StateAt(*cur, t, shape_tolerance(cur->camera));
  if (!s) return false;
  std::vector<int64_t> next;
  for (int64_t f : step_times(cur->camera))
    if (f > t && static_cast<int>(next.size()) < frames) next.push_back(f);
  if (next.empty()) return false;
  annot::Command c;
  c.name = "Propagate";
  if (cur->kind == ObjectKind::kShape) {
    int64_t id = doc_.annotations().next_id();
    for (int64_t f : next) {
      Object o = *cur;
      o.id = id++;
      o.locked = false;
      o.keyframes.front().t_us = f;
      c.edits.push_back({o.id, std::nullopt, o});
    }
  } else {
    Object o = *cur;
    for (int64_t f : next) annot::SetBoxAt(&o, f, s->box);
    c.edits.push_back({o.id, std::nullopt, o});
  }
  const bool ok = doc_.apply(std::move(c));
  emit changed();
  return ok;
}

void AnnotationController::copy() {
  const Object* cur = selected_object();
  if (!cur) return;
  auto s = annot::StateAt(*cur, time_for(cur->camera), shape_tolerance(cur->camera));
  if (!s) return;
  Object o = *cur;
  o.keyframes = {annot::Keyframe{0, s->box, false, s->occluded, {}}};
  for (const auto& [k, v] : s->attributes)
    if (!o.attributes.count(k)) o.keyframes.front().attributes[k] = v;
  clipboard_ = o;
  emit status("Copied " + Q(o.label) + QString(" #%1").arg(cur->id));
}

std::optional<int64_t> AnnotationController::paste() {
  if (!clipboard_) return std::nullopt;
  Object o = *clipboard_;
  o.id = doc_.annotations().next_id();
  o.locked = o.hidden = false;
  o.source = "manual";
  o.keyframes.front().t_us = time_for(o.camera);
  if (!put(o, "Paste")) return std::nullopt;
  select(o.id);
  return o.id;
}

int AnnotationController::accept_detections(const std::vector<QRectF>& boxes, const QString& label) {
  auto labels = doc_.annotations().labels;
  const std::string name = label.isEmpty() ? "object" : label.toStdString();
  annot::Command c;
  c.name = "Accept detections";
  if (!doc_.annotations().label(name)) {
    labels.push_back({name, annot::DefaultLabelColor(labels.size()), {}});
    c.labels_after = labels;
  }
  int64_t id = doc_.annotations().next_id();
  for (const QRectF& r : boxes) {
    const Rect b = Clip(doc_.annotations(), "event", {r.x(), r.y(), r.width(), r.height()});
    if (b.w < 1 || b.h < 1) continue;
    Object o;
    o.id = id++;
    o.label = name;
    o.camera = "event";
    o.kind = ObjectKind::kShape;
    o.source = "auto";
    o.keyframes.push_back({time_for("event"), b});
    c.edits.push_back({o.id, std::nullopt, o});
  }
  const int n = static_cast<int>(c.edits.size());
  if (n > 0) doc_.apply(std::move(c));
  emit changed();
  return n;
}

std::optional<int64_t> AnnotationController::derive_to_other_camera(double depth_m) {
  const Object* cur = selected_object();
  if (!cur || !seq_ || !seq_->rig) {
    if (cur) emit status("The sequence has no rig: boxes cannot be carried to the other camera");
    return std::nullopt;
  }
  auto d = annot::DeriveObject(*cur, *seq_->rig, doc_.annotations().next_id(), depth_m);
  if (!d) {
    emit status("The box does not land in the other camera's image");
    return std::nullopt;
  }
  for (auto& k : d->keyframes) k.box = Clip(doc_.annotations(), d->camera, k.box);
  d->source = "derived";
  if (!put(*d, "Copy to the other camera")) return std::nullopt;
  select(d->id);
  return d->id;
}

std::optional<int64_t> AnnotationController::next_keyframe() const {
  const Object* o = selected_object();
  if (!o) return std::nullopt;
  const auto t = annot::NextKeyframe(*o, time_for(o->camera));
  return t ? std::optional<int64_t>(timeline_time(o->camera, *t)) : std::nullopt;
}

std::optional<int64_t> AnnotationController::previous_keyframe() const {
  const Object* o = selected_object();
  if (!o) return std::nullopt;
  const auto t = annot::PreviousKeyframe(*o, time_for(o->camera));
  return t ? std::optional<int64_t>(timeline_time(o->camera, *t)) : std::nullopt;
}

bool AnnotationController::undo() {
  const std::string name = doc_.undo_name();
  const bool ok = doc_.undo();
  if (ok) emit status("Undid " + Q(name));
  if (selected_ && !doc_.annotations().object(*selected_)) selected_.reset();
  emit changed();
  return ok;
}

bool AnnotationController::redo() {
  const std::string name = doc_.redo_name();
  const bool ok = doc_.redo();
  if (ok) emit status("Redid " + Q(name));
  if (selected_ && !doc_.annotations().object(*selected_)) selected_.reset();
  emit changed();
  return ok;
}

Status AnnotationController::save(bool force) {
  if (path_.isEmpty()) return Status::InvalidArgument("no annotation file: use Save as");
  if (!may_write_) {
    const Status refused = Status::InvalidArgument(
        path_.toStdString() + " is outside " + write_root_.toStdString() +
        ", and the session chose it, not you: use Save as to choose where to write the annotations");
    emit status("Not saved: " + Q(refused.message()));
    return refused;
  }
  Status st = annot::SaveAnnotations(path_.toStdString(), doc_.annotations(), stamp_, force, &stamp_);
  if (st.code() == StatusCode::kConflict && interactive_ &&
      ask("Annotations changed on disk", Q(st.message()) + "\n\nOverwrite the file on disk with yours?"))
    st = annot::SaveAnnotations(path_.toStdString(), doc_.annotations(), stamp_, true, &stamp_);
  if (!st.ok()) {
    emit status("Not saved: " + Q(st.message()));
    return st;
  }
  doc_.mark_saved();
  start_journal();
  emit status("Saved " + path_);
  emit changed();
  return st;
}

Status AnnotationController::save_as(const QString& path) {
  path_ = path;
  may_write_ = true;  // the user chose it
  auto st = annot::StampOf(path.toStdString());
  if (!st.ok()) return st.status();
  stamp_ = *st;
  return save(/*force=*/true);  // the user chose the name, overwriting included
}

Status AnnotationController::export_to(const QString& path, annot::Format f, const QString& camera) {
  annot::ExportOptions opt;
  opt.camera = camera.toStdString();
  auto notes = annot::ExportAnnotations(doc_.annotations(), path.toStdString(), f, opt);
  if (!notes.ok()) {
    emit status("Not exported: " + Q(notes.status().message()));
    return notes.status();
  }
  QString m = "Exported " + path;
  for (const auto& n : *notes) {
    LogInfo("export {}: {}", path.toStdString(), n);
    m += "; " + Q(n);
  }
  emit status(m);
  return Status::Ok();
}

Status AnnotationController::import_from(const QString& path) {
  auto r = annot::ImportAnnotations(path.toStdString());
  if (!r.ok()) {
    emit status("Not imported (nothing changed): " + Q(r.status().message()));
    return r.status();
  }
  annot::Annotations a = std::move(r->annotations);
  // Image sizes the file did not carry come from the sequence.
  for (auto& c : a.cameras)
    if (const auto* cur = doc_.annotations().camera(c.name); cur && (c.width <= 0 || c.height <= 0)) {
      c.width = cur->width;
      c.height = cur->height;
    }
  for (const auto& cur : doc_.annotations().cameras)
    if (!a.camera(cur.name)) a.cameras.push_back(cur);
  const Status valid = annot::CheckValid(a, path.toStdString());
  if (!valid.ok()) {
    emit status("Not imported (nothing changed): " + Q(valid.message()));
    return valid;
  }
  doc_.replace_all(a, "Import " + path.toStdString());
  selected_.reset();
  label_ = 0;
  QString m = QString("Imported %1 objects from %2").arg(a.objects.size()).arg(path);
  for (const auto& n : r->notes) m += "; " + Q(n);
  emit status(m);
  emit changed();
  return Status::Ok();
}

std::vector<widgets::OverlayBox> AnnotationController::boxes_for(const std::string& camera) const {
  std::vector<widgets::OverlayBox> out;
  const auto& a = doc_.annotations();
  const int64_t t = time_for(camera);
  auto color = [&](const Object& o) {
    const annot::Label* l = a.label(o.label);
    QColor c(l ? Q(l->color) : QString("#ffffff"));
    return c.isValid() ? c : QColor(255, 255, 255);
  };
  for (const auto& o : a.objects) {
    if (o.hidden) continue;
    if (o.camera == camera) {
      auto s = annot::StateAt(o, t, shape_tolerance(camera));
      if (!s) continue;
      widgets::OverlayBox b;
      b.rect = QRectF(s->box.x, s->box.y, s->box.w, s->box.h);
      b.label = Q(o.label) + QString(" %1").arg(o.id) + (s->occluded ? " (occluded)" : "") + (o.locked ? " [locked]" : "");
      b.track_id = static_cast<int>(o.id);
      b.color = color(o);
      b.dashed = o.kind == ObjectKind::kTrack && !s->keyframe;
      b.selected = selected_ && *selected_ == o.id;
      out.push_back(b);
    } else if (seq_ && seq_->rig && selected_ && *selected_ == o.id) {
      // The selected object of the other camera through the rig (a plane 10 m away), for reference.
      auto s = annot::StateAt(o, time_for(o.camera), shape_tolerance(o.camera));
      if (!s) continue;
      auto d = annot::DeriveBox(s->box, o.camera, camera, *seq_->rig, 10.0);
      if (!d) continue;
      widgets::OverlayBox b;
      b.rect = QRectF(d->x, d->y, d->w, d->h);
      b.label = Q(o.label) + QString(" %1 (%2)").arg(o.id).arg(Q(o.camera));
      b.track_id = static_cast<int>(o.id);
      QColor c = color(o);
      c.setAlpha(150);
      b.color = c;
      b.dashed = true;
      out.push_back(b);
    }
  }
  return out;
}

std::vector<std::pair<qint64, qint64>> AnnotationController::coverage(const std::string& camera, double* fraction) const {
  std::vector<std::pair<qint64, qint64>> out;
  if (fraction) *fraction = 0;
  if (!seq_) return out;
  const int64_t t0 = seq_->events->info.t_first_us, t1 = seq_->events->info.t_last_us;
  double covered = 0;
  for (const auto& [a, b] : annot::CoveredIntervals(doc_.annotations(), camera, t1, shape_tolerance(camera))) {
    const int64_t x0 = std::max(a, t0), x1 = std::min(b, t1);
    if (x1 > x0) covered += static_cast<double>(x1 - x0);
    out.emplace_back(a, b);
  }
  if (fraction && t1 > t0) *fraction = covered / static_cast<double>(t1 - t0);
  return out;
}

std::vector<qint64> AnnotationController::selected_keyframes() const {
  std::vector<qint64> out;
  if (const Object* o = selected_object())
    for (const auto& k : o->keyframes) out.push_back(timeline_time(o->camera, k.t_us));
  return out;
}

}  // namespace saccade::app
