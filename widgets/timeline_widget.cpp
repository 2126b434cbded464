#include "widgets/timeline_widget.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>

namespace saccade::widgets {

TimelineWidget::TimelineWidget(QWidget* parent) : QWidget(parent) {
  setMinimumHeight(70);
  setFocusPolicy(Qt::ClickFocus);
  setMouseTracking(false);
}

void TimelineWidget::set_events(const EventBuffer* e) {
  events_ = e;
  recount();
  update();
}

void TimelineWidget::set_time(qint64 t) {
  t_ = t;
  update();
}

void TimelineWidget::set_visible(qint64 t0, qint64 t1) {
  v0_ = t0;
  v1_ = std::max(t1, t0 + 1);
  recount();
  update();
}

void TimelineWidget::set_in_out(qint64 t0, qint64 t1) {
  in_ = t0;
  out_ = t1;
  update();
}

void TimelineWidget::set_markers(std::vector<qint64> t) {
  markers_ = std::move(t);
  update();
}

QRect TimelineWidget::strip() const { return QRect(8, 4, std::max(1, width() - 16), std::max(1, height() - 26)); }

qint64 TimelineWidget::time_at(int x) const {
  const QRect s = strip();
  const double f = std::clamp((x - s.left()) / static_cast<double>(s.width()), 0.0, 1.0);
  return v0_ + static_cast<qint64>(std::llround(f * (v1_ - v0_)));
}

int TimelineWidget::x_of(qint64 t) const {
  const QRect s = strip();
  return s.left() + static_cast<int>(std::lround((t - v0_) * static_cast<double>(s.width()) / (v1_ - v0_)));
}

void TimelineWidget::recount() {
  counts_.assign(static_cast<size_t>(strip().width()), 0);
  if (!events_ || events_->empty()) return;
  const EventSpan all = events_->span();
  size_t prev = all.lower_bound(time_at(strip().left()));
  for (size_t c = 0; c < counts_.size(); ++c) {
    const size_t next = all.lower_bound(time_at(strip().left() + static_cast<int>(c) + 1));
    counts_[c] = next - prev;
    prev = next;
  }
}

void TimelineWidget::resizeEvent(QResizeEvent*) { recount(); }

void TimelineWidget::set_keyframes(std::vector<qint64> t) {
  keyframes_ = std::move(t);
  update();
}

void TimelineWidget::set_gaps(std::vector<std::pair<qint64, qint64>> gaps) {
  gaps_ = std::move(gaps);
  update();
}

void TimelineWidget::set_coverage(std::vector<std::pair<qint64, qint64>> intervals, const QString& label) {
  coverage_ = std::move(intervals);
  coverage_label_ = label;
  update();
}

void TimelineWidget::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(24, 29, 41));
  const QRect s = strip();
  p.fillRect(s, QColor(30, 37, 52));
  // In/out range.
  const int xi = std::clamp(x_of(in_), s.left(), s.right()), xo = std::clamp(x_of(out_), s.left(), s.right());
  p.fillRect(QRect(QPoint(xi, s.top()), QPoint(xo, s.bottom())), QColor(64, 126, 200, 40));
  // Event rate: a filled profile scaled to the largest column.
  const uint64_t peak = counts_.empty() ? 0 : *std::max_element(counts_.begin(), counts_.end());
  if (peak > 0) {
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(64, 126, 200));
    for (size_t c = 0; c < counts_.size(); ++c) {
      const int h = static_cast<int>(std::lround(counts_[c] * (s.height() - 4) / static_cast<double>(peak)));
      if (h > 0) p.drawRect(s.left() + static_cast<int>(c), s.bottom() - h, 1, h);
    }
  }
  // Gaps of a live stream (a drop): no events there.
  for (const auto& [a, b] : gaps_) {
    const int x0 = std::clamp(x_of(a), s.left(), s.right()), x1 = std::clamp(x_of(b), s.left(), s.right());
    if (x1 < s.left() || x0 > s.right()) continue;
    const QRect band(x0, s.top(), std::max(2, x1 - x0), s.height());
    p.fillRect(band, QColor(220, 70, 70, 90));
    if (band.width() > 30) {
      p.setPen(QColor(255, 170, 170));
      p.drawText(band, Qt::AlignCenter, "gap");
    }
  }
  // Markers.
  p.setPen(QColor(255, 143, 108));
  for (qint64 m : markers_) {
    const int x = x_of(m);
    if (x >= s.left() && x <= s.right()) p.drawLine(x, s.bottom() + 1, x, s.bottom() + 5);
  }
  // Annotation coverage along the top, and the selected track's keyframes.
  if (!coverage_label_.isEmpty()) {
    p.fillRect(QRect(s.left(), s.top(), s.width(), 4), QColor(60, 66, 82));
    for (const auto& [a, b] : coverage_) {
      const int x0 = std::clamp(x_of(a), s.left(), s.right()), x1 = std::clamp(x_of(b), s.left(), s.right());
      if (x1 >= x0) p.fillRect(QRect(x0, s.top(), std::max(1, x1 - x0), 4), QColor(120, 220, 108));
    }
    p.setPen(QColor(200, 230, 190));
    QFont cf = p.font();
    cf.setPointSizeF(8);
    p.setFont(cf);
    p.drawText(QRect(s.left() + 4, s.top() + 5, s.width() - 8, 14), Qt::AlignLeft, coverage_label_);
  }
  p.setRenderHint(QPainter::Antialiasing);
  p.setPen(QPen(QColor(20, 20, 20), 1));
  p.setBrush(QColor(255, 214, 80));
  for (qint64 k : keyframes_) {
    const int x = x_of(k);
    if (x < s.left() || x > s.right()) continue;
    const int y = s.center().y();
    const QPointF d[4] = {QPointF(x, y - 6), QPointF(x + 5, y), QPointF(x, y + 6), QPointF(x - 5, y)};
    p.drawPolygon(d, 4);
  }
  p.setRenderHint(QPainter::Antialiasing, false);
  p.setBrush(Qt::NoBrush);
  // Time axis: about one label per 90 px, at round steps.
  const double span_s = (v1_ - v0_) * 1e-6;
  const double raw = span_s * 90.0 / s.width();
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double stepsz = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
  p.setPen(QColor(154, 166, 191));
  QFont f = p.font();
  f.setPointSizeF(8);
  p.setFont(f);
  // Ticks at round times since the origin.
  const double first = std::ceil((v0_ - origin_) * 1e-6 / stepsz) * stepsz;
  for (double ts = first; ts <= (v1_ - origin_) * 1e-6 + 1e-12; ts += stepsz) {
    const int x = x_of(origin_ + static_cast<qint64>(std::llround(ts * 1e6)));
    p.drawLine(x, s.bottom() + 6, x, s.bottom() + 9);
    // Centred on its tick, but kept inside the widget (the first and last labels).
    const QString label = QString::number(std::abs(ts) < 0.5 * stepsz ? 0.0 : ts, 'f', stepsz < 0.01 ? 4 : stepsz < 1 ? 3 : 1) + " s";
    const int w = p.fontMetrics().horizontalAdvance(label) + 4;
    const int left = std::clamp(x - w / 2, 0, std::max(0, width() - w));
    p.drawText(QRect(left, s.bottom() + 9, w, 14), Qt::AlignHCenter, label);
  }
  // Playhead.
  const int xp = x_of(t_);
  if (xp >= s.left() && xp <= s.right()) {
    p.setPen(QPen(QColor(255, 255, 255), 2));
    p.drawLine(xp, s.top(), xp, s.bottom());
  }
}

void TimelineWidget::set_time_origin(qint64 origin_us) {
  origin_ = origin_us;
  update();
}

void TimelineWidget::mousePressEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) emit seek_requested(time_at(e->pos().x()));
  if (e->button() == Qt::RightButton) {
    drag_x_ = e->pos().x();
    drag_v0_ = v0_;
  }
}

void TimelineWidget::mouseMoveEvent(QMouseEvent* e) {
  if (e->buttons() & Qt::LeftButton) emit seek_requested(time_at(e->pos().x()));
  if ((e->buttons() & Qt::RightButton) && drag_x_ >= 0) {
    const qint64 dt = static_cast<qint64>((drag_x_ - e->pos().x()) * static_cast<double>(v1_ - v0_) / strip().width());
    emit visible_requested(drag_v0_ + dt, drag_v0_ + dt + (v1_ - v0_));
  }
}

void TimelineWidget::wheelEvent(QWheelEvent* e) {
  const double factor = e->angleDelta().y() > 0 ? 0.8 : 1.25;
  const qint64 around = time_at(static_cast<int>(e->position().x()));
  const double w = (v1_ - v0_) * factor;
  const double left = (around - v0_) * factor;
  emit visible_requested(static_cast<qint64>(around - left), static_cast<qint64>(around - left + w));
  e->accept();
}

}  // namespace saccade::widgets
