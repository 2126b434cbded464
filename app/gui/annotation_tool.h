// AnnotationTool: the mouse on one view (event or RGB) in Annotate mode. After
// N (or a label's number key) a drag draws a box; otherwise a click selects the
// box under the cursor, a drag moves it, and the handles of the selected box
// resize it. The edit becomes one command when the button is released; until
// then the tool only shows a preview.
#pragma once

#include <QObject>
#include <QPointF>
#include <QRectF>
#include <optional>
#include <string>
#include <vector>

#include "widgets/image_view.h"

namespace saccade::app {

class AnnotationController;

class AnnotationTool : public QObject {
  Q_OBJECT
 public:
  AnnotationTool(widgets::ImageView* view, std::string camera, AnnotationController* controller, QObject* parent);

  void set_enabled(bool on);
  bool enabled() const { return enabled_; }
  // The next drag draws a new box (of the current label); as a track unless `shape`.
  void arm_drawing(bool shape = false);
  bool armed() const { return armed_; }
  void cancel();
  const std::string& camera() const { return camera_; }
  widgets::ImageView* view() const { return view_; }

  // The controller's boxes with the drag in progress shown in place.
  std::vector<widgets::OverlayBox> decorate(std::vector<widgets::OverlayBox> boxes) const;

  // Mouse input in image coordinates (the view's signals, and tests).
  void press(QPointF p, Qt::MouseButton button);
  void move(QPointF p);
  void release(QPointF p, Qt::MouseButton button);

 signals:
  void preview_changed();
  void drawn();  // a drawing drag ended (the other views stop waiting for one)

 private:
  enum class Drag { kNone, kDraw, kMove, kResize };
  // Handle index under p of the selected box (0..7: corners and sides), or -1.
  int handle_at(const QRectF& r, QPointF p) const;
  QRectF dragged() const;

  widgets::ImageView* view_;
  std::string camera_;
  AnnotationController* c_;
  bool enabled_ = false, armed_ = false, armed_shape_ = false;
  Drag drag_ = Drag::kNone;
  QPointF start_, now_;
  QRectF original_;
  int64_t id_ = -1;
  int handle_ = -1;
};

}  // namespace saccade::app
