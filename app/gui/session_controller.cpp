#include "app/gui/session_controller.h"

#include <QAction>
#include <QDir>
#include <QSettings>
#include <QCryptographicHash>
#include <QFileDialog>
#include <QFileInfo>
#include <QMessageBox>

#include "app/gui/annotation_controller.h"
#include "app/gui/detection_panel.h"
#include "app/gui/form_state.h"
#include "app/gui/main_window.h"
#include "app/gui/sequence_views.h"
#include "app/gui/timeline_controller.h"
#include "app/gui/ttc_panel.h"
#include "app/gui/view_menu.h"
#include "engine/core/log.h"
#include "engine/io/frames.h"
#include "engine/repr/event_frame.h"
#include "engine/core/rig.h"
#include "engine/session/sequence.h"

namespace saccade::app {

namespace {

using nlohmann::json;

std::optional<std::pair<int64_t, int64_t>> Interval(const json& v, const char* key) {
  const auto it = v.find(key);
  if (it == v.end() || !it->is_array() || it->size() != 2 || !(*it)[0].is_number_integer() ||
      !(*it)[1].is_number_integer())
    return std::nullopt;
  return std::make_pair((*it)[0].get<int64_t>(), (*it)[1].get<int64_t>());
}

}  // namespace

SessionController::SessionController(MainWindow* window) : QObject(window), w_(window) {
  autosave_timer_.setSingleShot(true);
  autosave_timer_.setInterval(3000);
  connect(&autosave_timer_, &QTimer::timeout, this, &SessionController::autosave);
}

void SessionController::leave() {
  // A pending autosave belongs to the sequence being left, with its view as it is now.
  if (autosave_timer_.isActive()) {
    autosave_timer_.stop();
    autosave();
  }
  seq_.reset();
  session_.reset();
  path_.clear();
}

bool SessionController::set_sequence(std::shared_ptr<Sequence> seq) {
  leave();
  seq_ = std::move(seq);
  session_ = seq_ ? seq_->session : std::nullopt;
  path_ = session_ ? QString::fromStdString(session_->path) : QString();
  modified_ = view_moved_ = false;
  if (!session_ || session_->view.is_null()) return false;
  return apply_view(session_->view);
}

json SessionController::capture_view() const {
  const TimelineController* tl = w_->timeline();
  const SequenceViews* views = w_->views();
  json v;
  v["playhead_us"] = tl->time();
  v["visible_us"] = {tl->visible().begin_us, tl->visible().end_us};
  v["in_out_us"] = {tl->in_out().begin_us, tl->in_out().end_us};
  v["speed"] = tl->speed();
  v["loop"] = tl->loop();
  v["mode"] = ModeName(w_->mode());
  v["representation"] = views->mreq_representation()  ? "mreq"
                        : views->iwe_representation() ? "iwe"
                                                       : repr::RepresentationName(views->representation());
  v["event_view"] = CaptureEventView(*views);
  v["pipelines"] = {{"ttc", CaptureForm(w_->ttc_panel())}, {"detection", CaptureForm(w_->detection_panel())}};
  v["layout"] = w_->saveState().toBase64().toStdString();
  return v;
}

bool SessionController::apply_view(const json& v) {
  if (!v.is_object()) return false;
  applying_ = true;
  TimelineController* tl = w_->timeline();
  if (auto io = Interval(v, "in_out_us")) {
    tl->set_in(io->first);
    tl->set_out(io->second);
  }
  if (auto vis = Interval(v, "visible_us")) tl->set_visible(vis->first, vis->second);
  if (auto it = v.find("speed"); it != v.end() && it->is_number()) tl->set_speed(it->get<double>());
  if (auto it = v.find("loop"); it != v.end() && it->is_boolean()) tl->set_loop(it->get<bool>());
  if (auto it = v.find("mode"); it != v.end() && it->is_string())
    if (auto m = ParseMode(QString::fromStdString(it->get<std::string>()))) w_->set_mode(*m);
  if (auto it = v.find("representation"); it != v.end() && it->is_string())
    if (QAction* a = w_->findChild<QAction*>("rep-" + QString::fromStdString(it->get<std::string>()))) a->trigger();
  if (auto it = v.find("event_view"); it != v.end()) RestoreEventView(w_, w_->views(), *it);
  if (auto it = v.find("pipelines"); it != v.end() && it->is_object()) {
    if (auto t = it->find("ttc"); t != it->end()) RestoreForm(w_->ttc_panel(), *t);
    if (auto d = it->find("detection"); d != it->end()) RestoreForm(w_->detection_panel(), *d);
  }
  if (auto it = v.find("layout"); it != v.end() && it->is_string())
    w_->restoreState(QByteArray::fromBase64(QByteArray::fromStdString(it->get<std::string>())));
  bool playhead = false;
  if (auto it = v.find("playhead_us"); it != v.end() && it->is_number_integer()) {
    tl->seek(it->get<int64_t>());
    playhead = true;
  }
  applying_ = false;
  modified_ = view_moved_ = false;
  return playhead;
}

void SessionController::mark_modified() {
  if (applying_ || !seq_) return;
  modified_ = true;
  if (autosave_ && !path_.isEmpty()) autosave_timer_.start();
}

void SessionController::mark_view_moved() {
  if (applying_ || !seq_) return;
  view_moved_ = true;
  if (autosave_ && !path_.isEmpty()) autosave_timer_.start();
}

SessionFile SessionController::session_for(const QString& path) const {
  SessionFile s;
  const std::string p = path.toStdString();
  if (session_) {
    s = RelocateSession(*session_, p);
  } else {
    s = RelocateSession(SessionFile{}, p);
    s.sources["events"] = s.entry_for(seq_->path);
    // How the file was read (a text file's columns from the import dialog).
    if (seq_->events_read_options.is_object() && !seq_->events_read_options.empty())
      s.read_options["events"] = seq_->events_read_options;
  }
  // The annotation file the workstation works on, once it exists.
  const QString annotations = w_->annotations()->path();
  if (!annotations.isEmpty() && QFileInfo(annotations).isFile()) s.annotations = s.entry_for(annotations.toStdString());
  // The streams' offsets set by hand (the rig's own RGB offset stays in the rig).
  s.offsets_us = w_->views()->stream_offsets();
  s.view = capture_view();
  return s;
}

Status SessionController::save() {
  if (path_.isEmpty()) return Status::InvalidArgument("the workspace has no session file yet: use Save session as");
  return save_as(path_);
}

namespace {

QString Sha1(const std::string& s) {
  return QString::fromLatin1(QCryptographicHash::hash(QByteArray::fromStdString(s), QCryptographicHash::Sha1).toHex());
}

QString TrustKey(const SessionFile& s) { return "trustedSessions/" + Sha1(s.path); }

QString EntriesDigest(const SessionFile& s) {
  std::string all;
  for (const auto& e : s.outside_entries()) all += e + "\n";
  return Sha1(all);
}

}  // namespace

void TrustOutsideEntries(const SessionFile& s) {
  if (s.outside_entries().empty()) QSettings().remove(TrustKey(s));
  else QSettings().setValue(TrustKey(s), EntriesDigest(s));
}

bool OutsideEntriesTrusted(const SessionFile& s) {
  return !s.outside_entries().empty() && QSettings().value(TrustKey(s)).toString() == EntriesDigest(s);
}

Status SessionController::save_as(const QString& path) {
  if (!seq_) return Status::InvalidArgument("nothing is open: there is no workspace to save");
  const SessionFile s = session_for(path);
  if (!QDir().mkpath(QString::fromStdString(s.folder)))
    return Status::IoError("cannot create the folder " + s.folder + " for the session");
  const Status st = WriteSessionFile(s.path, s);
  if (!st.ok()) return st;
  TrustOutsideEntries(s);
  autosave_timer_.stop();
  session_ = s;
  path_ = QString::fromStdString(s.path);
  modified_ = view_moved_ = false;
  emit saved(path_);
  return st;
}

void SessionController::autosave() {
  if (!autosave_ || path_.isEmpty() || !(modified_ || view_moved_)) return;
  const Status st = save();
  if (!st.ok()) {
    LogWarn("autosave of the session failed: {}", st.message());
    emit status("Autosave of the session failed: " + QString::fromStdString(st.message()));
  }
}

namespace {

struct StreamRole {
  const char* role;
  const char* title;   // of the dialogs
  const char* filter;  // of the file dialog
  bool folder;         // an image folder, named by its images.txt / timestamps.txt
};
constexpr StreamRole kStreamRoles[] = {
    {"frames", "Add RGB stream: a video, or an image folder's images.txt / timestamps.txt",
     "Videos and image lists (*.mp4 *.avi *.mkv *.mov *.txt *.h5 *.hdf5);;All files (*)", true},
    {"depth", "Add depth stream: an image folder of 16-bit depth (mm), its images.txt / timestamps.txt",
     "Image lists (*.txt);;All files (*)", true},
    {"imu", "Add IMU log: t, gyro_x..z (rad/s), accel_x..z (m/s^2)", "CSV logs (*.csv *.txt);;All files (*)", false},
    {"odometry", "Add odometry log: t, px, py, pz, qx, qy, qz, qw[, vx, vy, vz]", "CSV logs (*.csv *.txt);;All files (*)",
     false},
};

const StreamRole* FindRole(const std::string& role) {
  for (const StreamRole& r : kStreamRoles)
    if (role == r.role) return &r;
  return nullptr;
}

}  // namespace

Status SessionController::add_stream(const std::string& role, const QString& path) {
  if (!FindRole(role)) return Status::InvalidArgument("'" + role + "' is not a stream that can be added");
  if (!session_ || path_.isEmpty())
    return Status::InvalidArgument("the workspace has no session file to add a stream to: save it as a session first");
  SACCADE_RETURN_IF_ERROR(CheckStreamFile(role, path.toStdString()));  // refused before the session names it
  SessionFile s = session_for(path_);
  s.sources[role] = s.entry_for(path.toStdString());
  SACCADE_RETURN_IF_ERROR(WriteSessionFile(s.path, s));
  session_ = s;
  modified_ = view_moved_ = false;
  emit saved(path_);
  return Status::Ok();
}

Status SessionController::attach_rig(const QString& path) {
  if (!session_ || path_.isEmpty())
    return Status::InvalidArgument("the workspace has no session file to attach a rig to: save it as a session first");
  SACCADE_RETURN_IF_ERROR(ReadRigJson(path.toStdString()).status());
  SessionFile s = session_for(path_);
  s.rig = s.entry_for(path.toStdString());
  SACCADE_RETURN_IF_ERROR(WriteSessionFile(s.path, s));
  session_ = s;
  modified_ = view_moved_ = false;
  emit saved(path_);
  return Status::Ok();
}

void SessionController::add_stream_interactively(const std::string& role) {
  const StreamRole* r = FindRole(role);
  if (!seq_ || !r) return;
  const QString title = QString(r->title).section(':', 0, 0);
  if (path_.isEmpty()) {
    QMessageBox::information(w_, title,
                             "Streams are combined in a session file: choose where to save this workspace's session first.");
    if (!save_interactively(true)) return;
  }
  QString path = QFileDialog::getOpenFileName(w_, r->title, QFileInfo(path_).absolutePath(), r->filter);
  if (path.isEmpty()) return;
  if (r->folder && path.endsWith(".txt")) path = QFileInfo(path).absolutePath();  // an image folder is named by its folder
  const Status st = add_stream(role, path);
  if (!st.ok()) {
    QMessageBox::warning(w_, title, QString::fromStdString(st.message()));
    return;
  }
  emit reload_requested();
}

bool SessionController::confirm_close(bool interactive) {
  if (!seq_) return true;
  if (autosave_ && !path_.isEmpty()) {
    autosave_timer_.stop();
    autosave();
    return true;
  }
  if (!interactive || !modified_) return true;
  const auto answer = QMessageBox::question(
      w_, "Unsaved session", path_.isEmpty() ? "Save this workspace (sources, settings, layout) as a session?"
                                             : "Save the session " + path_ + "?",
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  if (answer == QMessageBox::Discard) return true;
  if (answer == QMessageBox::Cancel) return false;
  return save_interactively(path_.isEmpty());
}

bool SessionController::save_interactively(bool choose_path) {
  QString path = path_;
  if (choose_path || path.isEmpty()) {
    const QString suggested =
        path_.isEmpty() && seq_ ? QFileInfo(QString::fromStdString(seq_->path)).absolutePath() + "/session.saccade" : path_;
    path = QFileDialog::getSaveFileName(w_, "Save session as", suggested, "Saccade sessions (*.saccade)");
    if (path.isEmpty()) return false;
    if (!path.endsWith(kSessionExtension)) path += kSessionExtension;
  }
  const Status st = save_as(path);
  if (!st.ok()) {
    QMessageBox::warning(w_, "Save session", QString::fromStdString(st.message()));
    return false;
  }
  emit status("Saved the session " + path_);
  return true;
}

}  // namespace saccade::app
