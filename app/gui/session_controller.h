// SessionController: the workspace as a session file. What is open (the
// sequence's sources, rig, ground truth, the annotation file) and how it is shown
// (playhead, visible range, in/out, speed, mode, event representation, the
// pipeline forms, the dock layout) are written to the session's "view" entry
// and brought back when the session is opened again.
//
// A workspace opened from a session file saves to it, and autosaves to it a few
// seconds after each change (when autosave is on). One opened from a single
// recording has no session file until "Save session as"; closing it after
// changing its settings asks whether to save one.
#pragma once

#include <QObject>
#include <QString>
#include <QTimer>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "engine/core/status.h"
#include "engine/session/session_file.h"

namespace saccade {
struct Sequence;
}

namespace saccade::app {

class MainWindow;

// A session this workstation wrote names its files outside its folder because
// the user put them there: its outside entries, exactly as written, are trusted
// when it is opened again (a session changed since, or from someone else, asks).
void TrustOutsideEntries(const SessionFile& s);
bool OutsideEntriesTrusted(const SessionFile& s);

class SessionController : public QObject {
  Q_OBJECT
 public:
  explicit SessionController(MainWindow* window);

  // A sequence was loaded: its session (if any) becomes the workspace's, and
  // its saved view is applied. Returns whether that view set the playhead.
  bool set_sequence(std::shared_ptr<Sequence> seq);
  // Another sequence is about to be shown: a pending autosave is written now and
  // the workspace has no session until set_sequence.
  void leave();
  // The session file ("" when the workspace has none yet).
  QString path() const { return path_; }
  // Settings changed since the last save (not counting playhead and zoom).
  bool modified() const { return modified_; }

  Status save();                         // to path(); InvalidArgument when there is none
  Status save_as(const QString& path);   // becomes path() when it succeeds
  // Autosave a few seconds after a change, when the workspace has a session file.
  void set_autosave(bool on) { autosave_ = on; }
  void set_autosave_delay_ms(int ms) { autosave_timer_.setInterval(ms); }

  // Adds a stream to the workspace's session, checked by reading it ("frames": a
  // video or an image folder; "depth": an image folder of 16-bit depth in mm;
  // "imu", "odometry": CSV logs), and writes the session; the caller reloads.
  // InvalidArgument when the workspace has no session file yet or the role is unknown.
  Status add_stream(const std::string& role, const QString& path);
  // Names a rig file (Saccade JSON, checked by reading it) as the session's rig and
  // writes the session; the caller reloads. InvalidArgument without a session file.
  Status attach_rig(const QString& path);
  // File > Add stream > ...: asks for the stream of `role` (and for a session file
  // first when there is none), then reloads the workspace with it.
  void add_stream_interactively(const std::string& role);
  // Before the window closes: autosaves, or asks to save (Save, Discard, Cancel)
  // when `interactive` and settings changed. False: the user cancelled.
  bool confirm_close(bool interactive);
  // File > Save session (as): asks for a name when there is no file or `choose_path`.
  bool save_interactively(bool choose_path);

  // The view state as saved, and applying one (also used by tests).
  nlohmann::json capture_view() const;
  bool apply_view(const nlohmann::json& view);

  // Something worth saving changed (settings), or only where one looks (playhead, zoom).
  void mark_modified();
  void mark_view_moved();

 signals:
  // Saved to `path` (after "Save session as", a new file).
  void saved(const QString& path);
  void status(const QString& message);
  // The session's streams changed on disk (add_stream): open it again.
  void reload_requested();

 private:
  SessionFile session_for(const QString& path) const;
  void autosave();

  MainWindow* w_;
  std::shared_ptr<Sequence> seq_;
  std::optional<SessionFile> session_;  // as read, or as last written
  QString path_;
  bool modified_ = false;
  bool view_moved_ = false;
  bool autosave_ = false;
  bool applying_ = false;  // changes made by apply_view are not the user's
  QTimer autosave_timer_;
};

}  // namespace saccade::app
