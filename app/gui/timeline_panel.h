// TimelinePanel: the timeline dock's content, a row of transport controls
// (play / pause, speed, time read-out) above the TimelineWidget, all wired to
// one TimelineController; also installs the timeline's keyboard shortcuts on
// the given window: Space play, Left / Right step 10 ms (Shift: 100 ms),
// Home / End, [ and ] set in / out, + / - speed.
#pragma once

#include <QWidget>
#include <functional>

class QComboBox;
class QLabel;
class QToolButton;

namespace saccade::widgets {
class TimelineWidget;
}

namespace saccade::app {

class TimelineController;

class TimelinePanel : public QWidget {
  Q_OBJECT
 public:
  TimelinePanel(TimelineController* controller, QWidget* shortcut_window, QWidget* parent = nullptr);
  widgets::TimelineWidget* timeline() const { return timeline_; }
  // Gets Left / Right first (dx -1 / +1, with Shift): returning true takes the
  // key (the Annotate mode nudges the selected box); false steps the playhead.
  void set_arrow_hook(std::function<bool(int dx, bool shift)> hook) { arrow_hook_ = std::move(hook); }

 private:
  void update_label();
  TimelineController* c_;
  widgets::TimelineWidget* timeline_;
  QToolButton* play_;
  QComboBox* speed_;
  QLabel* label_;
  std::function<bool(int, bool)> arrow_hook_;
};

}  // namespace saccade::app
