// AnnotationController: the annotations of the open sequence in the
// workstation. It owns the undoable document, its file (atomic saves that
// notice someone else's changes) and the journal that makes every edit
// survive a crash, and turns the Annotate mode's actions into commands at the
// playhead: on the event camera at the playhead's microsecond, on the RGB
// camera at the nearest frame.
#pragma once

#include <QObject>
#include <QRectF>
#include <QString>
#include <memory>
#include <optional>
#include <vector>

#include "engine/annot/annotation_store.h"
#include "engine/annot/document.h"
#include "engine/annot/formats.h"
#include "widgets/image_view.h"

class QTimer;
class QWidget;

namespace saccade {
struct Sequence;
}

namespace saccade::app {

class AnnotationController : public QObject {
  Q_OBJECT
 public:
  explicit AnnotationController(QWidget* dialog_parent, QObject* parent = nullptr);
  ~AnnotationController() override;

  // Opens the sequence's annotation file (the session's "annotations" entry, else
  // FILE.annotations.json beside what was opened), recovering a journal left by a
  // crash: asked when interactive, done (nothing lost) when not.
  void set_sequence(std::shared_ptr<Sequence> seq);
  void set_interactive(bool on) { interactive_ = on; }
  bool interactive() const { return interactive_; }
  bool has_sequence() const { return seq_ != nullptr; }
  const annot::Document& document() const { return doc_; }
  const annot::Annotations& annotations() const { return doc_.annotations(); }
  const QString& path() const { return path_; }
  // Whether the workstation may write path() (save, journal): it is inside the
  // session's folder (or the opened recording's), or the user chose it in a
  // Save as dialog in this run. A session's entry elsewhere is read, never
  // written, until the user chooses where edits go.
  bool may_write() const { return may_write_; }
  // The folder writes are allowed in without asking.
  const QString& write_root() const { return write_root_; }
  // What the last open recovered from a journal (0: nothing).
  uint64_t recovered_commands() const { return recovered_; }

  void set_time(int64_t t_us);
  int64_t time() const { return t_us_; }
  // The RGB frames' shift onto the event timeline (the session's frames offset plus
  // the rig's): a frame stamped t shows at t + shift, as in the views.
  void set_frame_shift_us(int64_t us);
  int64_t frame_shift_us() const { return frame_shift_us_; }
  // The time annotations on `camera` are made at: the playhead, or (RGB) the
  // timestamp of the frame shown at the playhead, on the frames' own clock.
  int64_t time_for(const std::string& camera) const;
  // An annotation time on `camera` as a playhead position on the event timeline.
  int64_t timeline_time(const std::string& camera, int64_t t_us) const;
  // The frame times edits step through on `camera` (RGB frames; the event camera every 33.3 ms).
  std::vector<int64_t> step_times(const std::string& camera) const;
  // How far from its time a shape still shows on `camera` (0 on the RGB frames, 5 ms on events).
  int64_t shape_tolerance(const std::string& camera) const;

  int current_label() const { return label_; }
  void set_current_label(int index);
  QString label_name(int index) const;
  bool add_label(const QString& name);

  std::optional<int64_t> selected() const { return selected_; }
  void select(std::optional<int64_t> id);
  const annot::Object* selected_object() const;

  // Edits, each one undoable command; false when nothing changed.
  std::optional<int64_t> add_box(const std::string& camera, const annot::Rect& box, bool track = true);
  bool set_box(int64_t id, const annot::Rect& box);
  bool nudge(double dx, double dy);
  bool toggle_keyframe();
  bool toggle_outside();
  bool toggle_occluded();
  bool toggle_lock();
  bool toggle_hide();
  bool delete_selected();
  bool set_label_of_selected(int index);
  bool set_attribute_of_selected(const QString& name, const QString& value);
  // Copies of the selected box on the next `frames` frames (a shape: new shapes;
  // a track: keyframes).
  bool propagate(int frames);
  void copy();
  std::optional<int64_t> paste();
  // The detection boxes (event camera) at the playhead, as shapes with source "auto".
  int accept_detections(const std::vector<QRectF>& event_boxes, const QString& label);
  // A copy of the selected object on the other camera, through the rig at `depth_m`.
  std::optional<int64_t> derive_to_other_camera(double depth_m = 10.0);
  // The selected object's next / previous keyframe, as a playhead position (timeline_time).
  std::optional<int64_t> next_keyframe() const;
  std::optional<int64_t> previous_keyframe() const;
  bool undo();
  bool redo();

  // Saves to path() (Ctrl+S). A file changed on disk by someone else is a
  // conflict: asked about when interactive, else refused.
  Status save(bool force = false);
  Status save_as(const QString& path);
  Status export_to(const QString& path, annot::Format f, const QString& camera = QString());
  // Replaces the annotations with the file's (one undoable step); a file that
  // fails to read changes nothing.
  Status import_from(const QString& path);

  // What the views draw at the current time on `camera`: its objects, and the
  // selected object of the other camera through the rig (dashed), when the
  // sequence has one.
  std::vector<widgets::OverlayBox> boxes_for(const std::string& camera) const;
  // Covered intervals of `camera` over the sequence, and their share of it.
  std::vector<std::pair<qint64, qint64>> coverage(const std::string& camera, double* fraction) const;
  // The selected object's keyframes as playhead positions (timeline_time), for the timeline.
  std::vector<qint64> selected_keyframes() const;

  // Forgets the unsaved edits (the user said so): the journal goes, the file stays as saved.
  void discard_changes();
  // Syncs the journal now (also done every 500 ms by a timer).
  void sync_journal();

 signals:
  void changed();       // content or selection: views, lists and the timeline refresh
  void time_changed();  // the playhead only: the views' boxes and the selection's read-out
  void status(const QString& message);

 private:
  bool put(const annot::Object& o, const std::string& what);
  void open_file(const QString& path);
  void start_journal();
  bool ask(const QString& title, const QString& text) const;

  QWidget* dialog_parent_;
  std::shared_ptr<Sequence> seq_;
  annot::Document doc_;
  annot::Journal journal_;
  annot::DiskStamp stamp_;
  QString path_;
  QString write_root_;
  bool may_write_ = false;
  QTimer* sync_timer_;
  int64_t t_us_ = 0;
  int64_t frame_shift_us_ = 0;
  int label_ = 0;
  std::optional<int64_t> selected_;
  std::optional<annot::Object> clipboard_;
  uint64_t recovered_ = 0;
  bool interactive_ = true;
};

}  // namespace saccade::app
