#include "app/gui/roi_tool.h"

#include <QRect>
#include <cmath>

#include "app/gui/sequence_views.h"
#include "widgets/image_view.h"

namespace saccade::app {

namespace {

// The whole pixels a drag from a to b covers.
QRect PixelRect(QPointF a, QPointF b) {
  const int x0 = static_cast<int>(std::floor(std::min(a.x(), b.x()))), y0 = static_cast<int>(std::floor(std::min(a.y(), b.y())));
  const int x1 = static_cast<int>(std::ceil(std::max(a.x(), b.x()))), y1 = static_cast<int>(std::ceil(std::max(a.y(), b.y())));
  return QRect(x0, y0, x1 - x0, y1 - y0);
}

}  // namespace

RoiTool::RoiTool(widgets::ImageView* view, SequenceViews* views, std::function<bool()> enabled, QObject* parent)
    : QObject(parent), view_(view), views_(views), enabled_(std::move(enabled)) {
  connect(view_, &widgets::ImageView::mouse_pressed, this, &RoiTool::press);
  connect(view_, &widgets::ImageView::mouse_moved, this, [this](QPointF p, Qt::MouseButtons) { move(p); });
  connect(view_, &widgets::ImageView::mouse_released, this, &RoiTool::release);
}

void RoiTool::press(QPointF p, Qt::MouseButton b, Qt::KeyboardModifiers mods) {
  if (b != Qt::LeftButton || !(mods & Qt::ShiftModifier) || !views_->sequence() || !enabled_()) return;
  dragging_ = true;
  from_ = p;
  view_->set_rubber_band(QRectF(PixelRect(p, p)));
}

void RoiTool::move(QPointF p) {
  if (dragging_) view_->set_rubber_band(QRectF(PixelRect(from_, p)));
}

void RoiTool::release(QPointF p, Qt::MouseButton b) {
  if (!dragging_ || b != Qt::LeftButton) return;
  dragging_ = false;
  view_->set_rubber_band(QRectF());
  const QRect r = PixelRect(from_, p);
  if (r.width() < 2 || r.height() < 2) return;  // a click, not a region
  views_->set_roi(r);
  emit changed();
}

}  // namespace saccade::app
