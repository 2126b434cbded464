// RoiTool: draws the event view's region of interest with Shift + left drag
// (outside Annotate mode, where the left button draws boxes), as Metavision
// Studio's ROI tool does; View > ROI > Clear ROI removes it.
#pragma once

#include <QObject>
#include <QPointF>
#include <functional>

namespace saccade::widgets {
class ImageView;
}

namespace saccade::app {

class SequenceViews;

class RoiTool : public QObject {
  Q_OBJECT
 public:
  // `enabled` says whether a Shift + left drag is the ROI's (checked at each press).
  RoiTool(widgets::ImageView* view, SequenceViews* views, std::function<bool()> enabled, QObject* parent);
  bool dragging() const { return dragging_; }

 signals:
  // After a drag set a new ROI.
  void changed();

 private:
  void press(QPointF p, Qt::MouseButton b, Qt::KeyboardModifiers mods);
  void move(QPointF p);
  void release(QPointF p, Qt::MouseButton b);
  widgets::ImageView* view_;
  SequenceViews* views_;
  std::function<bool()> enabled_;
  bool dragging_ = false;
  QPointF from_;
};

}  // namespace saccade::app
