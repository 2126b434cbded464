#include "widgets/image_view.h"

#include <algorithm>
#include <cmath>

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>

namespace saccade::widgets {

QColor TrackColor(int id) {
  static const QColor kColors[] = {QColor(255, 143, 66), QColor(120, 220, 108), QColor(60, 180, 240),
                                   QColor(240, 90, 200), QColor(240, 200, 80)};
  return kColors[static_cast<size_t>(std::max(0, id)) % 5];
}

ImageView::ImageView(QWidget* parent) : QWidget(parent) {
  setMinimumSize(160, 120);
  setMouseTracking(true);  // moves without a button: the pixel read-out
}

void ImageView::set_image(const QImage& image) {
  if (image.size() != image_.size()) zoom_ = 1.0, centre_ = QPointF(-1, -1);  // another sensor: fit it again
  image_ = image;
  update();
}

void ImageView::set_boxes(std::vector<OverlayBox> boxes) {
  boxes_ = std::move(boxes);
  update();
}

void ImageView::set_caption(const QString& caption) {
  caption_ = caption;
  update();
}

QRectF ImageView::fit_rect() const {
  if (image_.isNull()) return QRectF();
  const double s = std::min(width() / static_cast<double>(image_.width()), height() / static_cast<double>(image_.height()));
  const double w = image_.width() * s, h = image_.height() * s;
  return QRectF((width() - w) / 2, (height() - h) / 2, w, h);
}

QRectF ImageView::target_rect() const {
  const QRectF fit = fit_rect();
  if (fit.isNull() || zoom_ == 1.0) return fit;
  const double s = zoom_ * fit.width() / image_.width();
  const QPointF c = centre_.x() < 0 ? QPointF(image_.width() / 2.0, image_.height() / 2.0) : centre_;
  return QRectF(fit.center() - c * s, QSizeF(image_.width() * s, image_.height() * s));
}

void ImageView::set_zoom(double zoom, QPointF centre) {
  zoom_ = std::clamp(zoom, 1.0, 64.0);
  if (image_.isNull() || zoom_ == 1.0) {
    centre_ = QPointF(-1, -1);
  } else {
    // The visible half-extent in image pixels keeps the view inside the image.
    const double hw = image_.width() / (2 * zoom_), hh = image_.height() / (2 * zoom_);
    centre_ = QPointF(std::clamp(centre.x(), hw, image_.width() - hw), std::clamp(centre.y(), hh, image_.height() - hh));
  }
  update();
}

void ImageView::zoom_at(QPointF anchor, double factor) {
  const QRectF fit = fit_rect();
  if (fit.isNull()) return;
  const QPointF q = to_image(anchor);
  const double z = std::clamp(zoom_ * factor, 1.0, 64.0);
  const double s = z * fit.width() / image_.width();
  set_zoom(z, q - (anchor - fit.center()) / s);
}

void ImageView::reset_zoom() { set_zoom(1.0, QPointF()); }

void ImageView::set_roi(const QRectF& roi) {
  roi_ = roi;
  update();
}

void ImageView::set_rubber_band(const QRectF& r) {
  rubber_band_ = r;
  update();
}

void ImageView::set_legend(std::vector<std::pair<QColor, QString>> entries) {
  legend_ = std::move(entries);
  update();
}

void ImageView::wheelEvent(QWheelEvent* e) {
  const double steps = e->angleDelta().y() / 120.0;
  if (steps == 0) return;
  zoom_at(e->position(), std::pow(1.25, steps));
  e->accept();
}

QPointF ImageView::to_widget(const QPointF& p) const {
  const QRectF r = target_rect();
  if (r.isNull()) return QPointF();
  return QPointF(r.left() + (p.x() + 0.5) * r.width() / image_.width(), r.top() + (p.y() + 0.5) * r.height() / image_.height());
}

QPointF ImageView::to_image(const QPointF& w) const {
  const QRectF r = target_rect();
  if (r.isNull()) return QPointF();
  return QPointF((w.x() - r.left()) * image_.width() / r.width(), (w.y() - r.top()) * image_.height() / r.height());
}

double ImageView::image_per_widget() const {
  const QRectF r = target_rect();
  return r.isNull() ? 1.0 : image_.width() / r.width();
}

void ImageView::mousePressEvent(QMouseEvent* e) {
  setFocus(Qt::MouseFocusReason);
  if (e->button() == Qt::MiddleButton || e->button() == Qt::RightButton) {
    panning_ = true;
    pan_from_ = e->localPos();
  }
  emit mouse_pressed(to_image(e->localPos()), e->button(), e->modifiers());
}

void ImageView::mouseMoveEvent(QMouseEvent* e) {
  if (panning_ && zoom_ > 1.0) {
    const QRectF fit = fit_rect();
    const double s = zoom_ * fit.width() / image_.width();
    const QPointF c = centre_.x() < 0 ? QPointF(image_.width() / 2.0, image_.height() / 2.0) : centre_;
    set_zoom(zoom_, c - (e->localPos() - pan_from_) / s);
    pan_from_ = e->localPos();
  }
  emit mouse_moved(to_image(e->localPos()), e->buttons());
}

void ImageView::mouseReleaseEvent(QMouseEvent* e) {
  if (e->button() == Qt::MiddleButton || e->button() == Qt::RightButton) panning_ = false;
  emit mouse_released(to_image(e->localPos()), e->button());
}

void ImageView::set_markers(std::vector<OverlayMarker> markers) {
  markers_ = std::move(markers);
  update();
}

void ImageView::set_paths(std::vector<OverlayPath> paths) {
  paths_ = std::move(paths);
  update();
}

void ImageView::set_insets(std::vector<std::pair<QString, QImage>> insets) {
  insets_ = std::move(insets);
  update();
}

void ImageView::set_text_scale(double scale) {
  text_scale_ = std::clamp(scale, 0.5, 4.0);
  update();
}

void ImageView::paintEvent(QPaintEvent*) {
  struct Painted {
    ImageView* v;
    ~Painted() { emit v->painted(); }
  } painted_guard{this};
  QPainter p(this);
  p.fillRect(rect(), QColor(22, 27, 38));
  if (image_.isNull()) return;
  const QRectF zoomed = target_rect();
  p.setRenderHint(QPainter::SmoothPixmapTransform, image_.width() > zoomed.width());
  p.drawImage(zoomed, image_);
  const QRectF r = fit_rect();  // captions and insets stay put while zoomed
  if (!roi_.isEmpty()) {
    const QRectF roi(to_widget(roi_.topLeft() - QPointF(0.5, 0.5)), to_widget(roi_.bottomRight() - QPointF(0.5, 0.5)));
    QPainterPath outside;
    outside.addRect(zoomed);
    QPainterPath inside;
    inside.addRect(roi);
    p.fillPath(outside.subtracted(inside), QColor(0, 0, 0, 120));
    p.setPen(QPen(QColor(255, 214, 80), 1.5, Qt::DashLine));
    p.setBrush(Qt::NoBrush);
    p.drawRect(roi);
  }
  if (!rubber_band_.isEmpty()) {
    p.setPen(QPen(QColor(255, 214, 80), 1.5, Qt::DotLine));
    p.setBrush(Qt::NoBrush);
    p.drawRect(QRectF(to_widget(rubber_band_.topLeft() - QPointF(0.5, 0.5)),
                      to_widget(rubber_band_.bottomRight() - QPointF(0.5, 0.5))));
  }
  p.setRenderHint(QPainter::Antialiasing);
  QFont f = p.font();
  f.setPointSizeF(9 * text_scale_);
  f.setBold(true);
  p.setFont(f);
  const double line = 16 * text_scale_;  // height of a label's strip
  for (const auto& b : boxes_) {
    const QColor c = b.color.isValid() ? b.color : TrackColor(b.track_id);
    const QPointF tl = to_widget(b.rect.topLeft() - QPointF(0.5, 0.5));
    const QPointF br = to_widget(b.rect.bottomRight() - QPointF(0.5, 0.5));
    p.setPen(QPen(c, b.selected ? 3 : 2, b.dashed ? Qt::DashLine : Qt::SolidLine));
    p.setBrush(Qt::NoBrush);
    p.drawRect(QRectF(tl, br));
    if (b.selected) {
      // Resize handles on the corners and the middles of the sides.
      p.setPen(QPen(QColor(20, 20, 20), 1));
      p.setBrush(c);
      for (double fx : {0.0, 0.5, 1.0})
        for (double fy : {0.0, 0.5, 1.0})
          if (fx != 0.5 || fy != 0.5)
            p.drawRect(QRectF(tl.x() + fx * (br.x() - tl.x()) - 4, tl.y() + fy * (br.y() - tl.y()) - 4, 8, 8));
      p.setBrush(Qt::NoBrush);
    }
    const QString text = b.label + (b.track_id >= 0 && !b.color.isValid() ? QString(" #%1").arg(b.track_id) : QString());
    const QRectF tr(tl.x(), tl.y() - line, p.fontMetrics().horizontalAdvance(text) + 8, line);
    p.fillRect(tr, c);
    p.setPen(QColor(20, 20, 20));
    p.drawText(tr, Qt::AlignCenter, text);
  }
  for (const auto& path : paths_) {
    if (path.points.size() < 2) continue;
    QPolygonF line;
    for (const QPointF& q : path.points) line << to_widget(q - QPointF(0.5, 0.5));
    p.setPen(QPen(path.color, 2.5, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
    p.setBrush(Qt::NoBrush);
    p.drawPolyline(line);
    const QPointF end = line.back(), from = line[line.size() - 2];
    if (path.arrow) {
      const QPointF d = end - from;
      const double len = std::hypot(d.x(), d.y());
      if (len > 1e-6) {
        const QPointF u = d / len, n(-u.y(), u.x());
        const QPointF head[3] = {end, end - u * 11 + n * 5, end - u * 11 - n * 5};
        p.setBrush(path.color);
        p.drawPolygon(head, 3);
        p.setBrush(Qt::NoBrush);
      }
    }
    if (!path.label.isEmpty()) {
      p.setPen(path.color);
      p.drawText(end + QPointF(8, -6), path.label);
    }
  }
  // The caption wraps at word boundaries when the view is narrower than it, never
  // cut mid-word; insets stack in the top-right corner below it.
  const QRectF caption_box =
      caption_.isEmpty() ? QRectF()
                         : p.boundingRect(QRectF(r.left() + 8, r.top() + 6, std::max(40.0, r.width() - 16.0), 10 * line),
                                          Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap, caption_);
  // Where the insets go (top-right, below the caption), for the markers' labels to keep clear of.
  std::vector<QRectF> inset_boxes;
  {
    double iy = r.top() + (caption_.isEmpty() ? 6 : 6 + caption_box.height());
    for (const auto& inset : insets_) {
      const QImage& img = inset.second;
      if (img.isNull()) continue;
      const double w = std::min(0.28 * r.width(), 2.0 * img.width());
      const double h = w * img.height() / std::max(1, img.width());
      inset_boxes.emplace_back(r.right() - w - 8, iy, w + 4, h + line + 2);
      iy += h + line + 8;
    }
  }
  const auto covered = [&](const QRectF& t) {
    if (t.intersects(caption_box)) return true;
    for (const QRectF& b : inset_boxes)
      if (t.intersects(b)) return true;
    return false;
  };
  for (const auto& m : markers_) {
    const QPointF c = to_widget(m.pos);
    p.setPen(QPen(m.color, 2));
    p.setBrush(Qt::NoBrush);
    p.drawEllipse(c, 9, 9);
    p.drawLine(c - QPointF(14, 0), c + QPointF(14, 0));
    p.drawLine(c - QPointF(0, 14), c + QPointF(0, 14));
    // Above right of the marker; where that runs into the caption, an inset or
    // out of the view: below right, above left, below left.
    const QRectF text = p.boundingRect(QRectF(), Qt::AlignLeft, m.label);
    const QPointF tries[4] = {c + QPointF(12, -10), c + QPointF(12, 14 + text.height()),
                              c + QPointF(-12 - text.width(), -10), c + QPointF(-12 - text.width(), 14 + text.height())};
    QPointF at = tries[0];
    for (const QPointF& t : tries) {
      const QRectF box(t - QPointF(0, text.height()), text.size());
      if (r.contains(box) && !covered(box)) {
        at = t;
        break;
      }
    }
    p.drawText(at, m.label);
  }
  double y = r.top() + (caption_.isEmpty() ? 6 : 6 + caption_box.height());
  for (const auto& [label, img] : insets_) {
    if (img.isNull()) continue;
    const double w = std::min(0.28 * r.width(), 2.0 * img.width());
    const double h = w * img.height() / std::max(1, img.width());
    const QRectF box(r.right() - w - 6, y + line, w, h);
    p.fillRect(box.adjusted(-2, -line - 2, 2, 2), QColor(10, 14, 22, 220));
    p.drawImage(box, img);
    p.setPen(QColor(230, 235, 245));
    p.drawText(QRectF(box.left(), y, w, line), Qt::AlignLeft | Qt::AlignVCenter, label);
    y += h + line + 8;
  }
  if (!legend_.empty()) {
    // Bottom-left, one swatch and text per line, on a dark strip.
    QFont lf = p.font();
    lf.setBold(false);
    lf.setPointSizeF(8 * text_scale_);
    p.setFont(lf);
    const double row = 14 * text_scale_, sw = 10 * text_scale_;
    double wmax = 0;
    for (const auto& e : legend_) wmax = std::max<double>(wmax, p.fontMetrics().horizontalAdvance(e.second));
    const QRectF panel(r.left() + 6, r.bottom() - 6 - row * legend_.size() - 6, sw + 14 + wmax, row * legend_.size() + 6);
    p.fillRect(panel, QColor(10, 14, 22, 200));
    for (size_t i = 0; i < legend_.size(); ++i) {
      const double y = panel.top() + 3 + row * i;
      p.fillRect(QRectF(panel.left() + 5, y + (row - sw) / 2, sw, sw), legend_[i].first);
      p.setPen(QColor(230, 235, 245));
      p.drawText(QRectF(panel.left() + sw + 10, y, wmax + 4, row), Qt::AlignLeft | Qt::AlignVCenter, legend_[i].second);
    }
    p.setFont(f);
  }
  if (!caption_.isEmpty()) {
    // On a dark backing: the light text must stay readable over a bright image too.
    p.fillRect(caption_box.adjusted(-4, -2, 4, 2), QColor(16, 20, 28, 200));
    p.setPen(QColor(230, 235, 245));
    p.drawText(caption_box, Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap, caption_);
  }
}

}  // namespace saccade::widgets
