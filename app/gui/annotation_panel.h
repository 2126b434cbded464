// AnnotationPanel: the Annotations dock of the Annotate mode: the label to draw
// with, the objects list with a filter, the selected object's attributes, the
// annotated share of the sequence, and the mode's actions with CVAT's default
// shortcuts (customisable in the F1 list, kept in the settings).
#pragma once

#include <QMap>
#include <QWidget>
#include <functional>

class QAction;
class QComboBox;
class QFormLayout;
class QLabel;
class QLineEdit;
class QProgressBar;
class QTreeWidget;

namespace saccade::app {

class AnnotationController;
class AnnotationTool;

// What the dock says about where Ctrl+S writes.
QString SaveTargetText(const AnnotationController& c);

class AnnotationPanel : public QWidget {
  Q_OBJECT
 public:
  // Actions are added to `window` (so their shortcuts work wherever the focus is).
  AnnotationPanel(AnnotationController* controller, std::vector<AnnotationTool*> tools, QWidget* window,
                  QWidget* parent = nullptr);

  // Shortcuts and tools work only in the Annotate mode.
  void set_active(bool on);
  bool active() const { return active_; }
  QAction* action(const QString& name) const { return actions_.value(name, nullptr); }
  const QMap<QString, QAction*>& actions() const { return actions_; }
  QTreeWidget* objects() const { return objects_; }
  // The detections the "Accept detections" action takes (the Detection form's boxes at the playhead).
  void set_detection_source(std::function<std::vector<QRectF>()> boxes) { detections_ = std::move(boxes); }
  // Seeks the playhead (keyframe navigation, double-click on an object).
  void set_seek(std::function<void(qint64)> seek) { seek_ = std::move(seek); }
  // The arrow keys: nudges the selected box in Annotate mode (true), else leaves them to the timeline.
  bool arrow(int dx, int dy, bool shift);
  void show_shortcuts();
  // Ctrl+S: saves to the file, or asks where (Save as) when there is none or the
  // workstation may not write it (a session's entry outside its folder).
  void save();
  void save_as();

 signals:
  void export_requested();
  void import_requested();

 private:
  QAction* add(const QString& name, const QString& text, const QKeySequence& key, std::function<void()> fn);
  void refresh();
  void rebuild_attributes();

  AnnotationController* c_;
  std::vector<AnnotationTool*> tools_;
  QWidget* window_;
  QComboBox* label_ = nullptr;
  QLineEdit* filter_ = nullptr;
  QTreeWidget* objects_ = nullptr;
  QLabel* info_ = nullptr;
  QFormLayout* attrs_ = nullptr;
  QWidget* attrs_box_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QMap<QString, QAction*> actions_;
  std::function<std::vector<QRectF>()> detections_;
  std::function<void(qint64)> seek_;
  bool active_ = false;
  bool refreshing_ = false;
};

}  // namespace saccade::app
