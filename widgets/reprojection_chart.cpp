#include "widgets/reprojection_chart.h"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <cmath>

namespace saccade::widgets {

namespace {
const QColor kFirst(70, 140, 230), kSecond(240, 160, 50), kSelected(255, 255, 255);
}

ReprojectionChart::ReprojectionChart(QWidget* parent) : QWidget(parent) {
  setObjectName("ReprojectionChart");
  setMinimumHeight(160);
  setMouseTracking(false);
  setToolTip(
      "Reprojection error (RMS) per pose. Click a bar to select its pose (Ctrl adds), double-click "
      "to show it.");
}

void ReprojectionChart::set_data(std::vector<QString> names, std::vector<double> first_px,
                                 std::vector<double> second_px, double threshold_px,
                                 const QString& first_label, const QString& second_label) {
  names_ = std::move(names);
  two_ = !second_px.empty();
  first_ = std::move(first_px);
  second_ = std::move(second_px);
  first_.resize(names_.size(), 0.0);
  second_.resize(names_.size(), 0.0);
  first_label_ = first_label;
  second_label_ = second_label;
  threshold_ = threshold_px;
  double sum = 0;
  for (size_t i = 0; i < names_.size(); ++i) sum += first_[i] + second_[i];
  mean_ = names_.empty() ? 0.0 : sum / ((two_ ? 2.0 : 1.0) * static_cast<double>(names_.size()));
  selected_.clear();
  update();
  emit selection_changed();
}

std::vector<int> ReprojectionChart::above_threshold() const {
  std::vector<int> out;
  if (threshold_ <= 0) return out;
  for (size_t i = 0; i < names_.size(); ++i)
    if (first_[i] > threshold_ || second_[i] > threshold_) out.push_back(static_cast<int>(i));
  return out;
}

void ReprojectionChart::set_selection(const std::set<int>& s) {
  selected_.clear();
  for (int i : s)
    if (i >= 0 && i < static_cast<int>(names_.size())) selected_.insert(i);
  update();
  emit selection_changed();
}

QRectF ReprojectionChart::plot_rect() const {
  const int left = fontMetrics().horizontalAdvance("0.000") + 12, line = fontMetrics().height();
  return QRectF(left, line + 8, std::max(10, width() - left - 10),
                std::max(10, height() - 3 * line - 12));
}

double ReprojectionChart::y_max() const {
  double m = std::max(threshold_, 0.0);
  for (size_t i = 0; i < names_.size(); ++i) m = std::max({m, first_[i], second_[i]});
  return m > 0 ? m * 1.12 : 1.0;
}

QRectF ReprojectionChart::bar_rect(int i, int camera) const {
  if (i < 0 || i >= static_cast<int>(names_.size()) || (camera == 1 && !two_)) return {};
  const QRectF r = plot_rect();
  const double slot = r.width() / static_cast<double>(names_.size());
  const double bw = std::max(1.0, slot * (two_ ? 0.36 : 0.72));
  const double v = camera == 0 ? first_[i] : second_[i];
  const double h = r.height() * std::clamp(v / y_max(), 0.0, 1.0);
  const double x = r.left() + slot * i + slot * 0.14 + camera * bw;
  return QRectF(x, r.bottom() - h, bw, h);
}

int ReprojectionChart::pose_at(double x) const {
  const QRectF r = plot_rect();
  if (names_.empty() || x < r.left() || x > r.right()) return -1;
  return std::clamp(
      static_cast<int>((x - r.left()) / (r.width() / static_cast<double>(names_.size()))), 0,
      static_cast<int>(names_.size()) - 1);
}

void ReprojectionChart::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), palette().base());
  const QRectF r = plot_rect();
  p.setPen(palette().text().color());
  p.drawText(QRectF(0, 2, width(), fontMetrics().height()), Qt::AlignHCenter,
             "Reprojection error per pose (RMS, px)");
  if (names_.empty()) {
    p.drawText(r, Qt::AlignCenter, "No calibration yet");
    return;
  }
  const double ym = y_max();
  // Y axis: four labelled ticks.
  p.setPen(QColor(150, 150, 150));
  for (int k = 0; k <= 4; ++k) {
    const double v = ym * k / 4.0, y = r.bottom() - r.height() * k / 4.0;
    p.drawLine(QPointF(r.left() - 3, y), QPointF(r.right(), y));
    p.drawText(QRectF(0, y - 8, r.left() - 5, 16), Qt::AlignRight | Qt::AlignVCenter,
               QString::number(v, 'f', 2));
  }
  for (int i = 0; i < static_cast<int>(names_.size()); ++i) {
    const bool sel = selected_.count(i) > 0;
    for (int c = 0; c < (two_ ? 2 : 1); ++c) {
      const QRectF b = bar_rect(i, c);
      p.fillRect(b, c == 0 ? kFirst : kSecond);
      if (sel) {
        p.setPen(QPen(kSelected, 2));
        p.drawRect(b);
      }
    }
    const double slot = r.width() / static_cast<double>(names_.size());
    if (slot > fontMetrics().horizontalAdvance("00") || i % 5 == 0) {
      p.setPen(sel ? palette().highlight().color() : palette().text().color());
      p.drawText(QRectF(r.left() + slot * i, r.bottom() + 2, slot, fontMetrics().height()),
                 Qt::AlignHCenter, QString::number(i + 1));
    }
  }
  const auto hline = [&](double v, const QColor& col, Qt::PenStyle style, const QString& label) {
    const double y = r.bottom() - r.height() * std::clamp(v / ym, 0.0, 1.0);
    p.setPen(QPen(col, 1.5, style));
    p.drawLine(QPointF(r.left(), y), QPointF(r.right(), y));
    p.drawText(
        QRectF(r.left() + 4, y - fontMetrics().height(), r.width() - 8, fontMetrics().height()),
        Qt::AlignRight, label);
  };
  hline(mean_, QColor(120, 200, 120), Qt::DashLine,
        QString("overall mean %1 px").arg(mean_, 0, 'f', 3));
  if (threshold_ > 0)
    hline(threshold_, QColor(220, 60, 60), Qt::SolidLine,
          QString("outlier threshold %1 px").arg(threshold_, 0, 'f', 3));
  // Legend and axis name.
  const double ly = height() - fontMetrics().height() - 2;
  p.fillRect(QRectF(r.left(), ly + 3, 12, 10), kFirst);
  p.setPen(palette().text().color());
  p.drawText(QPointF(r.left() + 16, ly + 12), first_label_);
  if (two_) {
    const double x2 = r.left() + 24 + fontMetrics().horizontalAdvance(first_label_);
    p.fillRect(QRectF(x2, ly + 3, 12, 10), kSecond);
    p.drawText(QPointF(x2 + 16, ly + 12), second_label_);
  }
  p.drawText(QRectF(r.left(), ly, r.width(), fontMetrics().height()), Qt::AlignRight, "pose");
}

void ReprojectionChart::mousePressEvent(QMouseEvent* e) {
  const int i = pose_at(e->pos().x());
  drag_from_ = i;
  if (i < 0) return;
  std::set<int> s =
      (e->modifiers() & (Qt::ControlModifier | Qt::ShiftModifier)) ? selected_ : std::set<int>();
  if ((e->modifiers() & Qt::ControlModifier) && s.count(i))
    s.erase(i);
  else
    s.insert(i);
  set_selection(s);
}

void ReprojectionChart::mouseMoveEvent(QMouseEvent* e) {
  const int i = pose_at(e->pos().x());
  if (drag_from_ < 0 || i < 0 || !(e->buttons() & Qt::LeftButton)) return;
  std::set<int> s;
  for (int k = std::min(i, drag_from_); k <= std::max(i, drag_from_); ++k) s.insert(k);
  if (s != selected_) set_selection(s);
}

void ReprojectionChart::mouseDoubleClickEvent(QMouseEvent* e) {
  const int i = pose_at(e->pos().x());
  if (i >= 0) emit pose_activated(i);
}

}  // namespace saccade::widgets
