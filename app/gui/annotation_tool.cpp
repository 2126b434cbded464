#include "app/gui/annotation_tool.h"

#include <cmath>

#include "app/gui/annotation_controller.h"
#include "engine/annot/annotation.h"

namespace saccade::app {

namespace {

// Handles: 0 top-left, 1 top, 2 top-right, 3 right, 4 bottom-right, 5 bottom, 6 bottom-left, 7 left.
QPointF HandlePos(const QRectF& r, int h) {
  const double xs[8] = {0, 0.5, 1, 1, 1, 0.5, 0, 0}, ys[8] = {0, 0, 0, 0.5, 1, 1, 1, 0.5};
  return QPointF(r.left() + xs[h] * r.width(), r.top() + ys[h] * r.height());
}

}  // namespace

AnnotationTool::AnnotationTool(widgets::ImageView* view, std::string camera, AnnotationController* controller,
                               QObject* parent)
    : QObject(parent), view_(view), camera_(std::move(camera)), c_(controller) {
  connect(view_, &widgets::ImageView::mouse_pressed, this,
          [this](QPointF p, Qt::MouseButton b, Qt::KeyboardModifiers) { press(p, b); });
  connect(view_, &widgets::ImageView::mouse_moved, this, [this](QPointF p, Qt::MouseButtons) { move(p); });
  connect(view_, &widgets::ImageView::mouse_released, this, [this](QPointF p, Qt::MouseButton b) { release(p, b); });
}

void AnnotationTool::set_enabled(bool on) {
  enabled_ = on;
  if (!on) cancel();
  view_->setCursor(on ? Qt::CrossCursor : Qt::ArrowCursor);
}

void AnnotationTool::arm_drawing(bool shape) {
  if (!enabled_) return;
  armed_ = true;
  armed_shape_ = shape;
}

void AnnotationTool::cancel() {
  armed_ = false;
  drag_ = Drag::kNone;
  emit preview_changed();
}

int AnnotationTool::handle_at(const QRectF& r, QPointF p) const {
  const double tol = 6 * view_->image_per_widget();
  for (int h = 0; h < 8; ++h) {
    const QPointF d = HandlePos(r, h) - p;
    if (std::abs(d.x()) <= tol && std::abs(d.y()) <= tol) return h;
  }
  return -1;
}

void AnnotationTool::press(QPointF p, Qt::MouseButton button) {
  if (!enabled_ || button != Qt::LeftButton) return;
  start_ = now_ = p;
  if (armed_) {
    drag_ = Drag::kDraw;
    emit preview_changed();
    return;
  }
  const auto& a = c_->annotations();
  const int64_t t = c_->time_for(camera_);
  const int64_t tol = c_->shape_tolerance(camera_);
  auto rect_of = [&](const annot::Object& o) -> std::optional<QRectF> {
    if (o.camera != camera_ || o.hidden) return std::nullopt;
    auto s = annot::StateAt(o, t, tol);
    if (!s) return std::nullopt;
    return QRectF(s->box.x, s->box.y, s->box.w, s->box.h);
  };
  // The selected box's handles first, then the smallest box under the cursor.
  if (const annot::Object* sel = c_->selected_object()) {
    if (auto r = rect_of(*sel); r && !sel->locked) {
      const int h = handle_at(*r, p);
      if (h >= 0) {
        drag_ = Drag::kResize;
        handle_ = h;
        id_ = sel->id;
        original_ = *r;
        return;
      }
    }
  }
  std::optional<int64_t> hit;
  double best = 1e300;
  for (const auto& o : a.objects) {
    auto r = rect_of(o);
    if (!r || !r->contains(p)) continue;
    const double area = r->width() * r->height();
    if (area < best) {
      best = area;
      hit = o.id;
      original_ = *r;
    }
  }
  c_->select(hit);
  if (hit && !a.object(*hit)->locked) {
    drag_ = Drag::kMove;
    id_ = *hit;
  }
}

QRectF AnnotationTool::dragged() const {
  const QPointF d = now_ - start_;
  switch (drag_) {
    case Drag::kDraw: return QRectF(start_, now_).normalized();
    case Drag::kMove: return original_.translated(d);
    case Drag::kResize: {
      QRectF r = original_;
      const int h = handle_;
      if (h == 0 || h == 6 || h == 7) r.setLeft(r.left() + d.x());
      if (h == 2 || h == 3 || h == 4) r.setRight(r.right() + d.x());
      if (h == 0 || h == 1 || h == 2) r.setTop(r.top() + d.y());
      if (h == 4 || h == 5 || h == 6) r.setBottom(r.bottom() + d.y());
      return r.normalized();
    }
    case Drag::kNone: break;
  }
  return QRectF();
}

void AnnotationTool::move(QPointF p) {
  if (drag_ == Drag::kNone) return;
  now_ = p;
  emit preview_changed();
}

void AnnotationTool::release(QPointF p, Qt::MouseButton button) {
  if (drag_ == Drag::kNone || button != Qt::LeftButton) return;
  now_ = p;
  const QRectF r = dragged();
  const Drag d = drag_;
  drag_ = Drag::kNone;
  const annot::Rect box{r.x(), r.y(), r.width(), r.height()};
  if (d == Drag::kDraw) {
    armed_ = false;
    c_->add_box(camera_, box, !armed_shape_);
    emit drawn();
  } else if ((now_ - start_).manhattanLength() > 0) {
    c_->set_box(id_, box);
  }
  emit preview_changed();
}

std::vector<widgets::OverlayBox> AnnotationTool::decorate(std::vector<widgets::OverlayBox> boxes) const {
  if (drag_ == Drag::kNone) return boxes;
  const QRectF r = dragged();
  if (drag_ == Drag::kDraw) {
    widgets::OverlayBox b;
    b.rect = r;
    b.label = c_->label_name(c_->current_label());
    b.color = QColor(255, 255, 255);
    b.dashed = true;
    boxes.push_back(b);
    return boxes;
  }
  for (auto& b : boxes)
    if (b.track_id == id_ && b.selected) b.rect = r;
  return boxes;
}

}  // namespace saccade::app
