// PlotPanel: stacked time-series plots (Qt Charts) sharing one time axis range,
// with a cursor line at the playhead, the value of every series at the cursor in
// the legend, click-to-seek, and min/max decimation per pixel column so long
// series stay fast and keep their peaks.
#pragma once

#include <QColor>
#include <QElapsedTimer>
#include <QString>
#include <QWidget>
#include <utility>
#include <vector>

class QTimer;
class QVBoxLayout;

namespace QtCharts {
class QChart;
class QChartView;
class QLineSeries;
class QValueAxis;
}  // namespace QtCharts

namespace saccade::widgets {

struct TimeSeries {
  QString name;
  QString unit;
  QColor color;
  std::vector<qint64> t_us;  // non-decreasing
  std::vector<double> value;
};

class PlotPanel : public QWidget {
  Q_OBJECT
 public:
  explicit PlotPanel(QWidget* parent = nullptr);
  ~PlotPanel() override;

  // Adds a plot holding `series` (one y axis); returns its index.
  int add_plot(const QString& title, std::vector<TimeSeries> series);
  void clear();
  int plot_count() const { return static_cast<int>(plots_.size()); }
  QString plot_title(int p) const;
  // The time range every plot shows, microseconds.
  std::pair<qint64, qint64> visible_range() const { return {t0_, t1_}; }
  // Index of the plot with this title (-1 if none).
  int find_plot(const QString& title) const;
  // Adds a series to plot p, or replaces the data of its series of the same name
  // (live results); returns the series index. The y range grows to fit.
  int set_series(int p, TimeSeries series);
  // Removes plot p's series with this name (if any).
  void remove_series(int p, const QString& name);
  int series_count(int p) const;
  const TimeSeries& series(int p, int s) const;
  // Time range every plot shows (linked zoom), microseconds; the plots are
  // redrawn at once, or, with a redraw interval set, at most that often.
  void set_visible(qint64 t0_us, qint64 t1_us);
  // The least time between two redraws of a moving range (0: every change, the
  // default; a live view scrolling every frame sets 40 ms).
  void set_min_redraw_ms(int ms) { min_redraw_ms_ = ms; }
  void set_cursor(qint64 t_us);
  // The x axes show seconds since this time (the application's one time base).
  // Until it is set, the first plot's first sample.
  void set_time_origin(qint64 origin_us);
  qint64 time_origin() const { return origin_; }
  // The y axis range of plot p (for tests).
  std::pair<double, double> y_range(int p) const;
  // The value of series `s` of plot `p` at time t (linear interpolation; NaN outside).
  double value_at(int p, int s, qint64 t_us) const;
  // Points drawn for series s of plot p (after decimation).
  int drawn_points(int p, int s) const;
  // Scales the titles, axis labels, legends and lines (demo mode: legible from
  // the back of a room); 1 is the working size. Applies to later plots too.
  void set_text_scale(double scale);
  double text_scale() const { return text_scale_; }
  // The point size of plot p's axis labels (for tests).
  double label_point_size(int p) const;

 signals:
  void seek_requested(qint64 t_us);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  struct Plot;
  void redraw(Plot& p);
  void redraw_all();
  QElapsedTimer since_redraw_;
  int min_redraw_ms_ = 0;
  QTimer* redraw_timer_ = nullptr;
  void apply_style(Plot& p);
  // Sets plot p's y axis to show [lo, hi] (the data's extent).
  void set_y_range(Plot* p, double lo, double hi);
  std::vector<Plot*> plots_;
  QVBoxLayout* layout_;
  qint64 t0_ = 0, t1_ = 1, cursor_ = 0;
  qint64 origin_ = 0;  // x axis shows seconds since this time
  bool origin_set_ = false;
  double text_scale_ = 1.0;
};

}  // namespace saccade::widgets
