#include "widgets/plot_panel.h"

#include <QAction>
#include <QTimer>

#include <QChart>
#include <QChartView>
#include <QLegendMarker>
#include <QLineSeries>
#include <QMouseEvent>
#include <QValueAxis>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <limits>

#include "widgets/plot_export.h"

using namespace QtCharts;

namespace saccade::widgets {

namespace {
QString title_with_unit(const QString& title, const QString& unit) { return title + " (" + unit + ")"; }
}  // namespace

struct PlotPanel::Plot {
  QChartView* view = nullptr;
  QChart* chart = nullptr;
  QValueAxis* x = nullptr;
  QValueAxis* y = nullptr;
  std::vector<TimeSeries> data;
  std::vector<QLineSeries*> lines;
  QLineSeries* cursor = nullptr;
  QString title;
  double data_lo = std::numeric_limits<double>::infinity(), data_hi = -std::numeric_limits<double>::infinity();
};

PlotPanel::PlotPanel(QWidget* parent) : QWidget(parent), layout_(new QVBoxLayout(this)) {
  redraw_timer_ = new QTimer(this);
  redraw_timer_->setSingleShot(true);
  connect(redraw_timer_, &QTimer::timeout, this, &PlotPanel::redraw_all);
  layout_->setContentsMargins(0, 0, 0, 0);
  layout_->setSpacing(0);
  // Right-click: export the picture or the visible data.
  auto* export_action = new QAction("Export plots (PNG, SVG, CSV)...", this);
  connect(export_action, &QAction::triggered, this, [this] { ExportPlotsDialog(*this); });
  addAction(export_action);
  setContextMenuPolicy(Qt::ActionsContextMenu);
}

PlotPanel::~PlotPanel() { clear(); }

void PlotPanel::clear() {
  for (Plot* p : plots_) {
    layout_->removeWidget(p->view);
    delete p->view;
    delete p;
  }
  plots_.clear();
}

int PlotPanel::add_plot(const QString& title, std::vector<TimeSeries> series) {
  auto* p = new Plot();
  p->chart = new QChart();
  p->chart->setTitle(title);
  p->title = title;
  p->chart->setBackgroundBrush(QColor(30, 37, 52));
  p->chart->setTitleBrush(QColor(217, 224, 237));
  p->chart->legend()->setLabelColor(QColor(217, 224, 237));
  p->chart->legend()->setAlignment(Qt::AlignRight);
  p->chart->setMargins(QMargins(4, 2, 4, 2));
  p->x = new QValueAxis();
  p->y = new QValueAxis();
  for (QValueAxis* a : {p->x, p->y}) {
    a->setLabelsColor(QColor(154, 166, 191));
    a->setGridLineColor(QColor(50, 60, 80));
    a->setTickCount(6);
  }
  // Three y labels fit the short stacked plots; more are elided to "...".
  p->y->setTickCount(3);
  p->x->setLabelFormat("%.2f s");
  p->y->setLabelFormat("%.3g");
  p->chart->addAxis(p->x, Qt::AlignBottom);
  p->chart->addAxis(p->y, Qt::AlignLeft);
  if (!series.empty() && !series.front().unit.isEmpty()) p->chart->setTitle(title_with_unit(title, series.front().unit));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (auto& s : series) {
    auto* line = new QLineSeries();
    line->setName(s.name);
    line->setPen(QPen(s.color, 1.5 * text_scale_));
    line->setUseOpenGL(false);
    p->chart->addSeries(line);
    line->attachAxis(p->x);
    line->attachAxis(p->y);
    p->lines.push_back(line);
    for (double v : s.value)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!origin_set_ && !s.t_us.empty() && (plots_.empty() && p->data.empty())) origin_ = s.t_us.front();
  }
  if (lo > hi) lo = 0, hi = 1;
  set_y_range(p, lo, hi);
  p->cursor = new QLineSeries();
  p->cursor->setPen(QPen(QColor(255, 255, 255, 200), 1));
  p->chart->addSeries(p->cursor);
  p->cursor->attachAxis(p->x);
  p->cursor->attachAxis(p->y);
  for (QLegendMarker* m : p->chart->legend()->markers(p->cursor)) m->setVisible(false);
  p->data = std::move(series);
  p->view = new QChartView(p->chart, this);
  p->view->setRenderHint(QPainter::Antialiasing);
  p->view->viewport()->installEventFilter(this);
  layout_->addWidget(p->view);
  plots_.push_back(p);
  apply_style(*p);
  redraw(*p);
  return static_cast<int>(plots_.size()) - 1;
}

void PlotPanel::apply_style(Plot& p) {
  QFont labels;
  labels.setPointSizeF(7.5 * text_scale_);
  p.x->setLabelsFont(labels);
  p.y->setLabelsFont(labels);
  QFont title;
  title.setPointSizeF(8.5 * text_scale_);
  title.setBold(true);
  p.chart->setTitleFont(title);
  QFont legend;
  legend.setPointSizeF(8 * text_scale_);
  p.chart->legend()->setFont(legend);
  for (size_t i = 0; i < p.lines.size() && i < p.data.size(); ++i) p.lines[i]->setPen(QPen(p.data[i].color, 1.5 * text_scale_));
  // Low enough that a sequence with five plots (events, IMU, odometry, TTC) keeps the views' room.
  p.view->setMinimumHeight(static_cast<int>(70 * text_scale_));
}

void PlotPanel::set_text_scale(double scale) {
  text_scale_ = std::clamp(scale, 0.5, 4.0);
  for (Plot* p : plots_) apply_style(*p);
}

double PlotPanel::label_point_size(int p) const { return plots_[static_cast<size_t>(p)]->x->labelsFont().pointSizeF(); }

QString PlotPanel::plot_title(int p) const { return plots_[static_cast<size_t>(p)]->title; }

int PlotPanel::find_plot(const QString& title) const {
  for (size_t i = 0; i < plots_.size(); ++i)
    if (plots_[i]->title == title) return static_cast<int>(i);
  return -1;
}

int PlotPanel::series_count(int p) const { return static_cast<int>(plots_[static_cast<size_t>(p)]->data.size()); }

const TimeSeries& PlotPanel::series(int p, int s) const {
  return plots_[static_cast<size_t>(p)]->data[static_cast<size_t>(s)];
}

int PlotPanel::set_series(int pi, TimeSeries series) {
  Plot& p = *plots_[static_cast<size_t>(pi)];
  size_t k = 0;
  while (k < p.data.size() && p.data[k].name != series.name) ++k;
  if (k == p.data.size()) {
    auto* line = new QLineSeries();
    line->setName(series.name);
    line->setPen(QPen(series.color, 1.5 * text_scale_));
    p.chart->addSeries(line);
    line->attachAxis(p.x);
    line->attachAxis(p.y);
    p.lines.push_back(line);
    p.data.push_back(TimeSeries());
  }
  double lo = p.data_lo, hi = p.data_hi;
  for (double v : series.value)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  set_y_range(&p, lo, hi);
  p.data[k] = std::move(series);
  redraw(p);
  set_cursor(cursor_);
  return static_cast<int>(k);
}

void PlotPanel::remove_series(int pi, const QString& name) {
  Plot& p = *plots_[static_cast<size_t>(pi)];
  for (size_t k = 0; k < p.data.size(); ++k)
    if (p.data[k].name == name) {
      p.chart->removeSeries(p.lines[k]);
      delete p.lines[k];
      p.lines.erase(p.lines.begin() + static_cast<ptrdiff_t>(k));
      p.data.erase(p.data.begin() + static_cast<ptrdiff_t>(k));
      return;
    }
}

void PlotPanel::set_visible(qint64 t0, qint64 t1) {
  t0_ = t0;
  t1_ = std::max(t1, t0 + 1);
  if (min_redraw_ms_ > 0 && since_redraw_.isValid() && since_redraw_.elapsed() < min_redraw_ms_) {
    if (!redraw_timer_->isActive()) redraw_timer_->start(min_redraw_ms_ - static_cast<int>(since_redraw_.elapsed()));
    return;
  }
  redraw_all();
}

void PlotPanel::redraw_all() {
  redraw_timer_->stop();
  since_redraw_.start();
  for (Plot* p : plots_) redraw(*p);
}

void PlotPanel::set_y_range(Plot* p, double lo, double hi) {
  p->data_lo = lo;
  p->data_hi = hi;
  if (hi - lo < 1e-12) hi = lo + 1;
  // Data that is never negative (rates, counts, times to collision) starts at 0;
  // round tick values, so that the three labels are short and never elided.
  double a = lo >= 0 ? 0.0 : lo - 0.05 * (hi - lo), b = hi + 0.05 * (hi - lo);
  p->y->setRange(a, b);
  p->y->applyNiceNumbers();
  if (lo >= 0 && p->y->min() < 0) p->y->setMin(0);
  p->y->setTickCount(3);  // three labels fit the short stacked plots; more are elided
}

std::pair<double, double> PlotPanel::y_range(int pi) const {
  const Plot& p = *plots_[static_cast<size_t>(pi)];
  return {p.y->min(), p.y->max()};
}

void PlotPanel::set_time_origin(qint64 origin_us) {
  origin_ = origin_us;
  origin_set_ = true;
  for (Plot* p : plots_) redraw(*p);
  set_cursor(cursor_);
}

void PlotPanel::set_cursor(qint64 t) {
  cursor_ = t;
  for (size_t pi = 0; pi < plots_.size(); ++pi) {
    Plot* p = plots_[pi];
    const double x = (t - origin_) * 1e-6;
    p->cursor->replace(QList<QPointF>{QPointF(x, p->y->min()), QPointF(x, p->y->max())});
    for (size_t s = 0; s < p->data.size(); ++s) {
      const double v = value_at(static_cast<int>(pi), static_cast<int>(s), t);
      p->lines[s]->setName(p->data[s].name + (std::isfinite(v) ? QString(" = %1").arg(v, 0, 'g', 4) : QString(" = -")));
    }
  }
}

double PlotPanel::value_at(int pi, int si, qint64 t) const {
  const TimeSeries& s = plots_[static_cast<size_t>(pi)]->data[static_cast<size_t>(si)];
  if (s.t_us.empty() || t < s.t_us.front() || t > s.t_us.back()) return std::nan("");
  const auto it = std::lower_bound(s.t_us.begin(), s.t_us.end(), t);
  const size_t i = static_cast<size_t>(it - s.t_us.begin());
  if (s.t_us[i] == t || i == 0) return s.value[i];
  const double f = static_cast<double>(t - s.t_us[i - 1]) / (s.t_us[i] - s.t_us[i - 1]);
  return s.value[i - 1] + f * (s.value[i] - s.value[i - 1]);
}

int PlotPanel::drawn_points(int p, int s) const { return plots_[static_cast<size_t>(p)]->lines[static_cast<size_t>(s)]->count(); }

void PlotPanel::redraw(Plot& p) {
  p.x->setRange((t0_ - origin_) * 1e-6, (t1_ - origin_) * 1e-6);
  const int columns = std::max(100, p.view ? p.view->width() : 800);
  for (size_t k = 0; k < p.data.size(); ++k) {
    const TimeSeries& s = p.data[k];
    QList<QPointF> pts;
    const auto a = std::lower_bound(s.t_us.begin(), s.t_us.end(), t0_);
    const auto b = std::upper_bound(s.t_us.begin(), s.t_us.end(), t1_);
    const size_t i0 = static_cast<size_t>(a - s.t_us.begin()), i1 = static_cast<size_t>(b - s.t_us.begin());
    if (i1 - i0 <= static_cast<size_t>(2 * columns)) {
      for (size_t i = (i0 > 0 ? i0 - 1 : i0); i < std::min(s.t_us.size(), i1 + 1); ++i)
        if (std::isfinite(s.value[i])) pts.append(QPointF((s.t_us[i] - origin_) * 1e-6, s.value[i]));
    } else {
      // Min and max of every pixel column, in time order, so peaks survive.
      size_t i = i0;
      for (int c = 0; c < columns && i < i1; ++c) {
        const qint64 ce = t0_ + (t1_ - t0_) * (c + 1) / columns;
        constexpr size_t kNone = static_cast<size_t>(-1);
        size_t imin = kNone, imax = kNone;
        size_t j = i;
        for (; j < i1 && s.t_us[j] < ce; ++j) {
          if (!std::isfinite(s.value[j])) continue;  // gaps (e.g. TTC when not closing)
          if (imin == kNone || s.value[j] < s.value[imin]) imin = j;
          if (imax == kNone || s.value[j] > s.value[imax]) imax = j;
        }
        if (imin == kNone) {
          i = j;
          continue;
        }
        const size_t first = std::min(imin, imax), second = std::max(imin, imax);
        pts.append(QPointF((s.t_us[first] - origin_) * 1e-6, s.value[first]));
        if (second != first) pts.append(QPointF((s.t_us[second] - origin_) * 1e-6, s.value[second]));
        i = j;
      }
    }
    p.lines[k]->replace(pts);
  }
}

bool PlotPanel::eventFilter(QObject* watched, QEvent* e) {
  if (e->type() == QEvent::MouseButtonPress) {
    for (Plot* p : plots_) {
      if (p->view->viewport() != watched) continue;
      const QPointF v = p->chart->mapToValue(static_cast<QMouseEvent*>(e)->pos());
      emit seek_requested(origin_ + static_cast<qint64>(std::llround(v.x() * 1e6)));
      return true;
    }
  }
  return QWidget::eventFilter(watched, e);
}

}  // namespace saccade::widgets
