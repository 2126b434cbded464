#include "app/gui/calibration_results.h"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPushButton>
#include <QSpinBox>
#include <QSplitter>
#include <QTabWidget>
#include <array>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "app/gui/sequence_views.h"
#include "widgets/image_view.h"
#include "widgets/reprojection_chart.h"
#include "widgets/rig_view.h"

namespace saccade::app {

namespace {

QString Pm(double v, double sd, int prec) {
  if (sd > 0) return QString("%1 &plusmn; %2").arg(v, 0, 'f', prec).arg(sd, 0, 'f', prec);
  return QString::number(v, 'f', prec);
}

QString CameraRow(const QString& name, const CameraModel& c, const std::array<double, 9>& sd,
                  double rms, double mean) {
  return QString(
             "<tr><td><b>%1</b></td><td>%2</td><td>%3</td><td>%4</td><td>%5</td><td>%6</td><td>%7</td></tr>")
      .arg(name, Pm(c.fx(), sd[0], 2), Pm(c.fy(), sd[1], 2), Pm(c.cx(), sd[2], 2),
           Pm(c.cy(), sd[3], 2))
      .arg(rms, 0, 'f', 3)
      .arg(mean, 0, 'f', 3);
}

}  // namespace

CalibrationResults::CalibrationResults(QWidget* parent) : QWidget(parent) {
  setObjectName("CalibrationResults");
  auto* layout = new QVBoxLayout(this);
  numbers_ = new QLabel("No calibration yet.", this);
  numbers_->setObjectName("CalibrationNumbers");
  numbers_->setTextFormat(Qt::RichText);
  numbers_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  numbers_->setWordWrap(true);
  layout->addWidget(numbers_);
  auto* split = new QSplitter(Qt::Vertical, this);
  auto* top = new QWidget(split);
  auto* tl = new QVBoxLayout(top);
  tl->setContentsMargins(0, 0, 0, 0);
  chart_ = new widgets::ReprojectionChart(top);
  tl->addWidget(chart_, 1);
  auto* buttons = new QHBoxLayout;
  propose_ = new QPushButton("Select proposed outliers", top);
  propose_->setToolTip("Select the poses whose error is above median + 3 MAD");
  exclude_ = new QPushButton("Exclude selected and recalibrate", top);
  exclude_->setObjectName("ExcludeAndRecalibrate");
  exclude_->setEnabled(false);
  buttons->addWidget(propose_);
  buttons->addWidget(exclude_);
  buttons->addStretch();
  tl->addLayout(buttons);
  split->addWidget(top);
  tabs_ = new QTabWidget(split);
  auto* res = new QWidget(tabs_);
  auto* rl = new QVBoxLayout(res);
  auto* rbar = new QHBoxLayout;
  residual_camera_ = new QComboBox(res);
  residual_camera_->addItems({"Event camera", "RGB camera"});
  magnify_ = new QSpinBox(res);
  magnify_->setRange(1, 500);
  magnify_->setValue(50);
  magnify_->setPrefix("vectors x");
  rbar->addWidget(new QLabel("Residuals of the selected pose in", res));
  rbar->addWidget(residual_camera_);
  rbar->addWidget(magnify_);
  rbar->addStretch();
  rl->addLayout(rbar);
  residual_view_ = new widgets::ImageView(res);
  residual_view_->setObjectName("ResidualView");
  rl->addWidget(residual_view_, 1);
  tabs_->addTab(res, "Residuals");
  coverage_view_ = new widgets::ImageView(tabs_);
  coverage_view_->setObjectName("CoverageView");
  tabs_->addTab(coverage_view_, "Coverage");
  rectified_view_ = new widgets::ImageView(tabs_);
  rectified_view_->setObjectName("RectifiedView");
  tabs_->addTab(rectified_view_, "Rectified");
  auto* rigw = new QWidget(tabs_);
  auto* rgl = new QVBoxLayout(rigw);
  pattern_centric_ = new QCheckBox("Pattern-centric (the board fixed, the rig at each pose)", rigw);
  rgl->addWidget(pattern_centric_);
  rig_view_ = new widgets::RigView(rigw);
  rgl->addWidget(rig_view_, 1);
  tabs_->addTab(rigw, "Rig 3-D");
  split->addWidget(tabs_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 2);
  layout->addWidget(split, 1);

  connect(chart_, &widgets::ReprojectionChart::selection_changed, this, [this] {
    exclude_->setEnabled(!chart_->selection().empty());
    if (!chart_->selection().empty()) show_pose(*chart_->selection().rbegin());
  });
  connect(chart_, &widgets::ReprojectionChart::pose_activated, this, [this](int i) {
    show_pose(i);
    tabs_->setCurrentIndex(0);
  });
  connect(propose_, &QPushButton::clicked, this, &CalibrationResults::select_proposed);
  connect(exclude_, &QPushButton::clicked, this, [this] {
    const auto sel = selected_poses();
    if (!sel.empty()) emit exclude_requested(sel);
  });
  connect(residual_camera_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this] { show_pose(shown_); });
  connect(magnify_, qOverload<int>(&QSpinBox::valueChanged), this, [this] { show_pose(shown_); });
  connect(pattern_centric_, &QCheckBox::toggled, rig_view_, &widgets::RigView::set_pattern_centric);
}

void CalibrationResults::set_outcome(const CalibrationOutcome& o, const ExtractedPoses& poses,
                                     const calib::CheckerboardOptions& board) {
  outcome_ = &o;
  poses_ = &poses;
  rectified_pose_ = -1;
  // An event camera alone: its own errors and coverage; no RGB camera, pairs or rig.
  const bool alone = o.event_only.has_value();
  residual_camera_->setCurrentIndex(0);
  residual_camera_->setEnabled(!alone);
  for (int t = 2; t < tabs_->count(); ++t) tabs_->setTabEnabled(t, !alone);
  if (alone) {
    tabs_->setCurrentIndex(0);
    numbers_->setText(summary_text());
    std::vector<QString> names;
    std::vector<double> e1;
    for (const auto& r : o.event_residuals) names.push_back(QString::fromStdString(r.name)), e1.push_back(r.rms_px);
    const double thr = calib::OutlierThreshold(o.event_only->per_view_rms_px);
    chart_->set_data(names, e1, {}, std::isfinite(thr) ? thr : 0.0);
    coverage_view_->set_image(CoverageImage(o.event_coverage, poses.event_size, "Event camera"));
    coverage_view_->set_caption(QString("Corners per cell: %1 % of the event camera's cells covered")
                                    .arg(100 * calib::CoverageFraction(o.event_coverage), 0, 'f', 0));
    show_pose(names.empty() ? -1 : 0);
    return;
  }
  const calib::StereoResult& s = o.result.stereo;
  numbers_->setText(summary_text());
  std::vector<QString> names;
  std::vector<double> e1, e2;
  for (size_t i = 0; i < o.event_residuals.size() && i < o.rgb_residuals.size(); ++i) {
    names.push_back(QString::fromStdString(o.event_residuals[i].name));
    e1.push_back(o.event_residuals[i].rms_px);
    e2.push_back(o.rgb_residuals[i].rms_px);
  }
  // The threshold of the outlier proposal, on the pairs' pooled errors.
  const double thr = calib::OutlierThreshold(s.per_view_rms_px);
  chart_->set_data(names, e1, e2, std::isfinite(thr) ? thr : 0.0);
  rig_view_->set_rig(s.first_camera, s.second_camera, s.second_from_first, o.event_from_board,
                     (board.inner_cols + 1) * board.square_m,
                     (board.inner_rows + 1) * board.square_m, -board.square_m, -board.square_m);
  QImage a = CoverageImage(o.event_coverage, poses.event_size, "Event camera"),
         b = CoverageImage(o.rgb_coverage, poses.rgb_size, "RGB camera");
  b = b.scaledToHeight(a.height(), Qt::SmoothTransformation);
  QImage both(a.width() + b.width() + 8, a.height(), QImage::Format_RGB32);
  both.fill(QColor(30, 37, 52));
  QPainter p(&both);
  p.drawImage(0, 0, a);
  p.drawImage(a.width() + 8, 0, b);
  p.end();
  coverage_view_->set_image(both);
  coverage_view_->set_caption(
      QString("Corners per cell: event camera %1 %, RGB camera %2 % of the cells covered")
          .arg(100 * calib::CoverageFraction(o.event_coverage), 0, 'f', 0)
          .arg(100 * calib::CoverageFraction(o.rgb_coverage), 0, 'f', 0));
  show_pose(names.empty() ? -1 : 0);
}

QString CalibrationResults::summary_text() const {
  if (!outcome_) return "No calibration yet.";
  const CalibrationOutcome& o = *outcome_;
  if (o.event_only) {
    const calib::MonoResult& m = *o.event_only;
    std::array<double, 9> sd{};
    for (size_t i = 0; i < sd.size() && i < m.intrinsics_std.size(); ++i) sd[i] = m.intrinsics_std[i];
    QString t =
        "<table cellspacing=6><tr><th></th><th>fx</th><th>fy</th><th>cx</th><th>cy</th><th>RMS "
        "px</th><th>mean px</th></tr>";
    t += CameraRow("Event", m.camera, sd, m.rms_px, m.mean_px);
    t += "</table>";
    t += QString("The event camera alone, from %1 poses; corners cover %2 % of the sensor")
             .arg(m.views.size())
             .arg(100 * calib::CoverageFraction(o.event_coverage), 0, 'f', 0);
    if (!o.event_corners.empty()) t += "<br>" + QString::fromStdString(o.event_corners).toHtmlEscaped();
    if (!m.outlier_views.empty())
      t += QString("<br>Proposed outliers: %1").arg(QString::fromStdString([&] {
             std::string l;
             for (const auto& v : m.outlier_views) l += (l.empty() ? "" : ", ") + v;
             return l;
           }()));
    return t;
  }
  const calib::StereoResult& s = o.result.stereo;
  const Eigen::Vector3d T = s.second_from_first.translation;
  const Eigen::AngleAxisd aa(s.second_from_first.rotation);
  QString t =
      "<table cellspacing=6><tr><th></th><th>fx</th><th>fy</th><th>cx</th><th>cy</th><th>RMS "
      "px</th><th>mean px</th></tr>";
  // Standard deviations: the joint refinement's, else each camera's own (OpenCV's).
  const auto sd = [&](const calib::MonoResult& m, const std::array<double, 9>& joint) {
    if (s.joint_refined) return joint;
    std::array<double, 9> a{};
    for (size_t k = 0; k < a.size() && k < m.intrinsics_std.size(); ++k) a[k] = m.intrinsics_std[k];
    return a;
  };
  t += CameraRow("Event", s.first_camera, sd(s.first, s.first_std), s.first.rms_px, s.first.mean_px);
  t += CameraRow("RGB", s.second_camera, sd(s.second, s.second_std), s.second.rms_px, s.second.mean_px);
  t += "</table>";
  t += QString("Stereo RMS <b>%1 px</b> over %2 pairs%3; epipolar %4 px; rectified rows %5 px<br>")
           .arg(s.rms_px, 0, 'f', 3)
           .arg(s.pairs.size())
           .arg(s.joint_refined ? " (joint refinement)"
                                : " (OpenCV stereo, too few pairs to refine jointly)")
           .arg(s.epipolar_px, 0, 'f', 3)
           .arg(o.rectified_row_error_px, 0, 'f', 3);
  t += QString("T = [%1, %2, %3] mm, rotation %4&deg;")
           .arg(T.x() * 1000, 0, 'f', 2)
           .arg(T.y() * 1000, 0, 'f', 2)
           .arg(T.z() * 1000, 0, 'f', 2)
           .arg(aa.angle() * 180 / M_PI, 0, 'f', 3);
  if (s.joint_refined)
    t += QString(" (&plusmn; %1, %2, %3 mm; &plusmn; %4, %5, %6&deg; about x, y, z)")
             .arg(s.translation_std[0] * 1000, 0, 'f', 2)
             .arg(s.translation_std[1] * 1000, 0, 'f', 2)
             .arg(s.translation_std[2] * 1000, 0, 'f', 2)
             .arg(s.rotation_std_deg[0], 0, 'f', 3)
             .arg(s.rotation_std_deg[1], 0, 'f', 3)
             .arg(s.rotation_std_deg[2], 0, 'f', 3);
  t += "<br>";
  const auto& tf = o.result.transfer;
  t += QString(
           "Event &rarr; RGB transfer, mean / RMS: at the pattern's depth (%1 m) <b>%2 / %3 px</b>; "
           "paper 001's Eqs. 3-6 %4 / %5 px; infinite homography %6 / %7 px")
           .arg(o.pattern_depth_m, 0, 'f', 2)
           .arg(tf.plane.mean_px, 0, 'f', 3)
           .arg(tf.plane.rms_px, 0, 'f', 3)
           .arg(tf.paper001.mean_px, 0, 'f', 2)
           .arg(tf.paper001.rms_px, 0, 'f', 2)
           .arg(tf.infinite_homography.mean_px, 0, 'f', 2)
           .arg(tf.infinite_homography.rms_px, 0, 'f', 2);
  if (o.corner_error)
    t += QString(
             "<br>Corners against the simulator's truth: event camera %1 px RMS (bias %2, %3), RGB "
             "camera %4 px RMS")
             .arg(o.corner_error->event_rms_px, 0, 'f', 3)
             .arg(o.corner_error->event_bias_px.x, 0, 'f', 3)
             .arg(o.corner_error->event_bias_px.y, 0, 'f', 3)
             .arg(o.corner_error->rgb_rms_px, 0, 'f', 3);
  if (!s.outlier_views.empty()) {
    QStringList l;
    for (const auto& n : s.outlier_views) l << QString::fromStdString(n);
    t += "<br><span style='color:#e06060'>Proposed outliers: " + l.join(", ") + "</span>";
  }
  return t;
}

std::vector<int> CalibrationResults::selected_poses() const {
  std::vector<int> out;
  if (!outcome_) return out;
  for (int i : chart_->selection())
    if (i >= 0 && i < static_cast<int>(outcome_->pose_indices.size()))
      out.push_back(outcome_->pose_indices[static_cast<size_t>(i)]);
  return out;
}

void CalibrationResults::select_proposed() {
  if (!outcome_) return;
  std::set<int> sel;
  const auto& pairs = outcome_->result.stereo.pairs;
  for (const auto& n : outcome_->result.stereo.outlier_views)
    for (size_t i = 0; i < pairs.size(); ++i)
      if (pairs[i] == n) sel.insert(static_cast<int>(i));
  chart_->set_selection(sel);
}

void CalibrationResults::show_pose(int i) {
  shown_ = i;
  if (!outcome_ || !poses_ || i < 0 || i >= static_cast<int>(outcome_->pose_indices.size())) {
    residual_view_->set_image(QImage());
    residual_view_->set_caption("Select a pose in the chart");
    return;
  }
  const bool rgb = residual_camera_->currentIndex() == 1 && !outcome_->rgb_residuals.empty();
  const auto& res =
      (rgb ? outcome_->rgb_residuals : outcome_->event_residuals)[static_cast<size_t>(i)];
  const size_t pi = static_cast<size_t>(outcome_->pose_indices[static_cast<size_t>(i)]);
  const auto& pose = poses_->poses[pi];
  // The view as drawn in the gallery, grey, so that the vectors stand out from the corner chain.
  const cv::Mat& view = rgb ? poses_->rgb_views[pi] : poses_->event_views[pi];
  const cv::Size full = rgb ? poses_->rgb_size : poses_->event_size;
  QImage img = ToQImage(view)
                   .convertToFormat(QImage::Format_Grayscale8)
                   .convertToFormat(QImage::Format_RGB32);
  const double s = full.width > 0 ? static_cast<double>(img.width()) / full.width : 1.0;
  QPainter p(&img);
  p.setRenderHint(QPainter::Antialiasing);
  const double m = magnify_->value();
  for (size_t k = 0; k < res.detected.size(); ++k) {
    const QPointF a(res.detected[k].x * s, res.detected[k].y * s);
    const QPointF d((res.reprojected[k].x - res.detected[k].x) * s * m,
                    (res.reprojected[k].y - res.detected[k].y) * s * m);
    p.setPen(QPen(QColor(255, 60, 200), 1.5));
    p.drawLine(a, a + d);
    p.setPen(QPen(QColor(60, 255, 120), 1));
    p.drawEllipse(a, 2, 2);
  }
  p.end();
  // The pair rectified (a corner on the same row in both): only when the pose changes,
  // not for another camera or magnification of the same one.
  if (static_cast<int>(pi) != rectified_pose_ && !outcome_->event_only) {
    rectified_pose_ = static_cast<int>(pi);
    const cv::Mat pair = calib::RectifiedPair(outcome_->result.stereo, poses_->event_views[pi],
                                              poses_->rgb_views[pi]);
    rectified_view_->set_image(pair.empty() ? QImage() : ToQImage(pair).copy());
    rectified_view_->set_caption(
        pair.empty() ? QString("No rectification for this camera model")
                     : QString("%1 rectified: event camera | RGB camera; mean row difference "
                               "of the corners over all pairs %2 px")
                           .arg(QString::fromStdString(pose.event.name))
                           .arg(outcome_->rectified_row_error_px, 0, 'f', 3));
  }
  residual_view_->set_image(img);
  residual_view_->set_caption(
      QString("%1, %2 camera: RMS %3 px; green: detected corners, magenta: error x%4 "
              "(towards the reprojection)")
          .arg(QString::fromStdString(pose.event.name), rgb ? "RGB" : "event")
          .arg(res.rms_px, 0, 'f', 3)
          .arg(magnify_->value()));
}

QImage CalibrationResults::CoverageImage(const cv::Mat& coverage, cv::Size image,
                                         const QString& title) {
  const int w = 480, h = image.width > 0 ? w * image.height / image.width : 360;
  QImage out(w, h, QImage::Format_RGB32);
  out.fill(Qt::black);
  if (coverage.empty()) return out;
  double mx = 1;
  cv::minMaxLoc(coverage, nullptr, &mx);
  // Cell colours from OpenCV's viridis map (dark: few corners); empty cells stay black.
  cv::Mat level, colour;
  coverage.convertTo(level, CV_8U, 255.0 / std::max(1.0, mx));
  cv::applyColorMap(level, colour, cv::COLORMAP_VIRIDIS);
  QPainter p(&out);
  const double cw = static_cast<double>(w) / coverage.cols,
               ch = static_cast<double>(h) / coverage.rows;
  for (int y = 0; y < coverage.rows; ++y)
    for (int x = 0; x < coverage.cols; ++x) {
      const int n = coverage.at<int>(y, x);
      const QRectF r(x * cw, y * ch, cw, ch);
      const cv::Vec3b c = colour.at<cv::Vec3b>(y, x);
      p.fillRect(r, n == 0 ? QColor(0, 0, 0) : QColor(c[2], c[1], c[0]));
      p.setPen(n == 0 ? QColor(200, 60, 60) : QColor(255, 255, 255));
      p.drawText(r, Qt::AlignCenter, QString::number(n));
    }
  p.setPen(Qt::white);
  p.drawText(QRectF(4, 2, w - 8, 18), Qt::AlignLeft, title);
  return out;
}

}  // namespace saccade::app
