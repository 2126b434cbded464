// ReprojectionChart: MATLAB's per-view error chart for a camera pair. One group
// of two bars per pose (event camera, RGB camera: each view's RMS reprojection
// error), the overall mean as a dashed line and the outlier threshold as a red
// one. Click a bar to select its pose (Ctrl or Shift adds to the selection; a
// drag across bars selects a range), double-click to look at it; the owner
// excludes the selection and recalibrates.
#pragma once

#include <QColor>
#include <QRectF>
#include <QWidget>
#include <set>
#include <vector>

namespace saccade::widgets {

class ReprojectionChart : public QWidget {
  Q_OBJECT
 public:
  explicit ReprojectionChart(QWidget* parent = nullptr);
  // Per pose: its name and each camera's error (px). threshold_px <= 0: no threshold line.
  // An empty second_px draws one series (a camera calibrated alone).
  void set_data(std::vector<QString> names, std::vector<double> first_px,
                std::vector<double> second_px, double threshold_px,
                const QString& first_label = "event", const QString& second_label = "RGB");
  size_t pose_count() const { return names_.size(); }
  const std::vector<QString>& names() const { return names_; }
  double mean_px() const { return mean_; }
  double threshold_px() const { return threshold_; }
  // Poses whose bar exceeds the threshold in either camera.
  std::vector<int> above_threshold() const;
  const std::set<int>& selection() const { return selected_; }
  void set_selection(const std::set<int>& s);
  // The bar of pose i in camera 0 (first) or 1 (second), in widget coordinates.
  QRectF bar_rect(int i, int camera) const;
  QSize sizeHint() const override { return QSize(520, 220); }

 signals:
  void selection_changed();
  void pose_activated(int index);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;

 private:
  QRectF plot_rect() const;
  double y_max() const;
  int pose_at(double x) const;
  std::vector<QString> names_;
  std::vector<double> first_, second_;
  QString first_label_, second_label_;
  double threshold_ = 0, mean_ = 0;
  bool two_ = true;  // an empty second series draws the first alone
  std::set<int> selected_;
  int drag_from_ = -1;
};

}  // namespace saccade::widgets
