#include "app/gui/detection_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTableWidget>
#include <QTimer>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "widgets/plot_panel.h"

namespace saccade::app {

namespace {

const char* kCountPlot = "Detections per window";
const char* kTimePlot = "Detection time";
const char* kChiPlot = "Relative contrast";

}  // namespace

DetectionPanel::DetectionPanel(widgets::PlotPanel* plots, QWidget* parent)
    : QWidget(parent), plots_(plots), job_(new DetectionJob(this)) {
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(new QLabel("<b>Detection</b>", this));
  auto* form = new QFormLayout();
  method_ = new QComboBox(this);
  method_->addItem("DBSCAN proposals (001)", static_cast<int>(DetectionMethod::kDbscan));
  method_->addItem("MREQ obstacles (002)", static_cast<int>(DetectionMethod::kMreq));
  method_->addItem("FAST time image", static_cast<int>(DetectionMethod::kFast));
  method_->addItem("Falanga (DBSCAN)", static_cast<int>(DetectionMethod::kFalanga));
  method_->setToolTip("DBSCAN clusters each window's active pixels into boxes; MREQ compensates ego-motion (IMU, "
                      "odometry, depth) and finds the moving obstacle in the Most Recent Event Queue image");
  form->addRow("Method", method_);
  window_ms_ = new QDoubleSpinBox(this);
  window_ms_->setRange(0.1, 1000);
  window_ms_->setDecimals(1);
  window_ms_->setValue(33.3);
  window_ms_->setSuffix(" ms");
  window_ms_->setToolTip("DBSCAN: the window of each event frame (paper 001: the RGB frame period). Obstacles: the fixed "
                         "window of the baselines and of the playhead detection (MREQ over a range adapts its own)");
  form->addRow("Window", window_ms_);
  eps_ = new QDoubleSpinBox(this);
  eps_->setObjectName("DetectionEps");
  eps_->setRange(0.5, 200);
  eps_->setValue(20);
  eps_->setSuffix(" px");
  form->addRow("DBSCAN eps", eps_);
  min_pts_ = new QSpinBox(this);
  min_pts_->setObjectName("DetectionMinPts");
  min_pts_->setRange(1, 1000);
  min_pts_->setValue(10);
  form->addRow("DBSCAN minPts", min_pts_);
  split_gap_ = new QSpinBox(this);
  split_gap_->setObjectName("DetectionSplitGap");
  split_gap_->setRange(0, 100);
  split_gap_->setValue(0);
  split_gap_->setSuffix(" px");
  split_gap_->setSpecialValueText("off (paper 001)");
  split_gap_->setToolTip("Cut clusters at sparse columns / rows at least this wide, keeping the whole cluster too "
                         "(3 px: AP@0.10 0.82 on car-park against 0.56 without)");
  form->addRow("Split at gaps", split_gap_);
  auto* classifier_row = new QHBoxLayout();
  classifier_ = new QLineEdit(this);
  classifier_->setPlaceholderText("no model: proposals stay unlabelled");
  classifier_->setClearButtonEnabled(true);
  classifier_->setToolTip("DBSCAN over a range: a HOG-SVM model (saccade-cli train-detector) that labels the proposals "
                          "on the RGB frames through the rig (paper 001's EPCNet); per-class AP in the table below");
  auto* browse = new QPushButton("...", this);
  browse->setToolTip("Choose a HOG-SVM model (.json)");
  browse->setMaximumWidth(32);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, "HOG-SVM model", classifier_->text(), "HOG-SVM model (*.json)");
    if (!f.isEmpty()) classifier_->setText(f);
  });
  classifier_row->addWidget(classifier_);
  classifier_row->addWidget(browse);
  form->addRow("Classifier", classifier_row);
  queue_k_ = new QSpinBox(this);
  queue_k_->setObjectName("DetectionQueueK");
  queue_k_->setRange(1, 255);
  queue_k_->setValue(detect::ObstacleParams().queue_k);
  queue_k_->setToolTip("Timestamps kept per pixel (K)");
  form->addRow("MREQ K", queue_k_);
  n_ = new QDoubleSpinBox(this);
  n_->setObjectName("DetectionN");
  n_->setRange(1, 1e6);
  n_->setDecimals(0);
  n_->setValue(detect::ObstacleParams().window.n);
  n_->setToolTip("Events in the 1 ms pre-evaluation window that signal an obstacle (N)");
  form->addRow("MREQ N", n_);
  layout->addLayout(form);
  const auto enable_fields = [this] {
    const bool dbscan = method_->currentData().toInt() == static_cast<int>(DetectionMethod::kDbscan);
    eps_->setEnabled(dbscan);
    min_pts_->setEnabled(dbscan);
    split_gap_->setEnabled(dbscan);
    classifier_->setEnabled(dbscan);
    // K and N are MREQ's own: the FAST and Falanga baselines use neither.
    const bool mreq = method_->currentData().toInt() == static_cast<int>(DetectionMethod::kMreq);
    queue_k_->setEnabled(mreq);
    n_->setEnabled(mreq);
  };
  connect(method_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this, enable_fields](int) {
    enable_fields();
    const bool dbscan = method_->currentData().toInt() == static_cast<int>(DetectionMethod::kDbscan);
    window_ms_->setValue(dbscan ? 33.3 : 10.0);
  });
  enable_fields();

  auto* buttons = new QHBoxLayout();
  run_ = new QPushButton("Run over range", this);
  run_->setShortcut(QKeySequence("Ctrl+D"));
  run_->setToolTip("Detect over the in/out range (or the whole sequence) in the background (Ctrl+D)");
  cancel_ = new QPushButton("Cancel", this);
  cancel_->setEnabled(false);
  buttons->addWidget(run_);
  buttons->addWidget(cancel_);
  layout->addLayout(buttons);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->hide();
  layout->addWidget(progress_);
  at_playhead_ = new QCheckBox("Detect at playhead (while scrubbing)", this);
  layout->addWidget(at_playhead_);
  result_ = new QLabel("", this);
  result_->setWordWrap(true);
  layout->addWidget(result_);
  image_ = new QLabel(this);
  image_->setMinimumSize(160, 110);
  image_->setAlignment(Qt::AlignCenter);
  image_->setStyleSheet("background: #111722; color: #8a96ad;");
  image_->setToolTip("The event image the obstacle detector saw (after threshold and filters)");
  layout->addWidget(image_);
  table_ = new QTableWidget(0, 2, this);
  table_->setHorizontalHeaderLabels({"metric", "value"});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->verticalHeader()->hide();
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setMinimumHeight(120);
  layout->addWidget(table_);
  class_table_ = new QTableWidget(0, 0, this);
  class_table_->verticalHeader()->hide();
  class_table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  class_table_->setToolTip("Classified proposals on the RGB frames: AP per GT class at each IoU threshold, and COCO AP");
  class_table_->setMinimumHeight(100);
  class_table_->hide();
  layout->addWidget(class_table_);
  layout->addStretch(1);

  playhead_timer_ = new QTimer(this);
  playhead_timer_->setSingleShot(true);
  playhead_timer_->setInterval(120);
  connect(playhead_timer_, &QTimer::timeout, this, &DetectionPanel::request_playhead);
  connect(run_, &QPushButton::clicked, this, &DetectionPanel::run_range);
  connect(cancel_, &QPushButton::clicked, job_, &DetectionJob::cancel);
  connect(at_playhead_, &QCheckBox::toggled, this, [this](bool on) {
    if (on) {
      playhead_timer_->start();
    } else {
      image_->clear();
      show_range_result(time_us_);
    }
  });
  connect(job_, &DetectionJob::progress, this, [this](double f) { progress_->setValue(static_cast<int>(1000 * f)); });
  connect(job_, &DetectionJob::finished, this, &DetectionPanel::on_finished);
  connect(job_, &DetectionJob::playhead_result, this,
          [this](qint64, const std::vector<QRectF>& boxes, const QImage& image, const QString& summary) {
            playhead_busy_ = false;
            result_->setText(summary);
            if (image.isNull())
              image_->clear();
            else
              image_->setPixmap(QPixmap::fromImage(image).scaled(image_->size(), Qt::KeepAspectRatio, Qt::FastTransformation));
            if (at_playhead_->isChecked())
              emit overlay_changed(DetectionOverlay{boxes, DetectionMethodName(settings().method), image});
            if (playhead_pending_) {
              playhead_pending_ = false;
              playhead_timer_->start();
            }
          });
  setEnabled(false);
}

DetectionPanel::~DetectionPanel() = default;

DetectionSettings DetectionPanel::settings() const {
  DetectionSettings s;
  s.method = static_cast<DetectionMethod>(method_->currentData().toInt());
  const int64_t window = std::max<int64_t>(100, static_cast<int64_t>(std::llround(window_ms_->value() * 1000)));
  s.proposals.window_us = window;
  s.proposals.cluster.dbscan.eps = eps_->value();
  s.proposals.cluster.dbscan.min_pts = min_pts_->value();
  s.proposals.cluster.split_gap_px = split_gap_->value();
  s.proposals.cluster.split_keep_whole = split_gap_->value() > 0;
  s.obstacle.fixed_window_us = window;
  s.obstacle.queue_k = queue_k_->value();
  s.obstacle.window.n = n_->value();
  s.classifier = classifier_->text().trimmed().toStdString();
  s.frames_shift_us = frames_shift_us_;
  return s;
}

void DetectionPanel::set_classifier(const QString& model_path) { classifier_->setText(model_path); }

void DetectionPanel::set_method(DetectionMethod m) { method_->setCurrentIndex(method_->findData(static_cast<int>(m))); }
void DetectionPanel::set_at_playhead(bool on) { at_playhead_->setChecked(on); }

void DetectionPanel::set_sequence(std::shared_ptr<Sequence> seq) {
  job_->cancel();
  seq_ = std::move(seq);
  table_->setRowCount(0);
  result_->clear();
  image_->clear();
  emit overlay_changed(std::nullopt);
  setEnabled(seq_ != nullptr);
  if (!seq_) return;
  from_us_ = seq_->events->info.t_first_us;
  to_us_ = seq_->events->info.t_last_us + 1;
  // A session with depth or IMU beside the events is an obstacle scene.
  if (seq_->session && (!seq_->session->source("imu").empty() || !seq_->session->source("depth").empty()))
    set_method(DetectionMethod::kMreq);
}

void DetectionPanel::set_live(bool on) {
  live_mode_ = on;
  playhead_timer_->setInterval(on ? 30 : 120);
  if (on && at_playhead_->isChecked()) playhead_timer_->start();
}

void DetectionPanel::set_time(qint64 t_us) {
  time_us_ = t_us;
  if (at_playhead_->isChecked()) {
    // Live: throttled rather than restarted, so a playhead moving every frame is followed.
    if (!(live_mode_ && playhead_timer_->isActive())) playhead_timer_->start();
  } else {
    show_range_result(t_us);
  }
}

void DetectionPanel::set_range(qint64 from_us, qint64 to_us) {
  from_us_ = from_us;
  to_us_ = to_us;
}

void DetectionPanel::request_playhead() {
  if (!seq_) return;
  if (playhead_busy_ || job_->running()) {
    playhead_pending_ = true;
    return;
  }
  playhead_busy_ = true;
  job_->run_at(seq_, settings(), time_us_);
}

void DetectionPanel::run_range() {
  if (!seq_) return;
  table_->setRowCount(0);
  run_->setEnabled(false);
  cancel_->setEnabled(true);
  progress_->setValue(0);
  progress_->show();
  emit status("Detecting over the range...");
  range_method_ = settings().method;
  job_->run_range(seq_, settings(), from_us_, to_us_);
}

void DetectionPanel::on_finished(bool ok, const QString& message) {
  run_->setEnabled(true);
  cancel_->setEnabled(false);
  progress_->hide();
  emit status(ok ? "Detection done: " + message : "Detection failed: " + message);
  if (!ok) {
    result_->setText(message);
    return;
  }
  const auto& windows = job_->windows();
  widgets::TimeSeries count{"detections", "", QColor(255, 140, 80), {}, {}};
  widgets::TimeSeries time{"ms per window", "ms", QColor(150, 200, 255), {}, {}};
  widgets::TimeSeries chi{"relative contrast", "", QColor(140, 230, 140), {}, {}};
  for (const auto& w : windows) {
    count.t_us.push_back(w.t1_us), count.value.push_back(static_cast<double>(w.boxes.size()));
    time.t_us.push_back(w.t1_us), time.value.push_back(w.ms);
    if (std::isfinite(w.chi)) chi.t_us.push_back(w.t1_us), chi.value.push_back(w.chi);
  }
  const auto put = [this](const char* title, widgets::TimeSeries s) {
    int p = plots_->find_plot(title);
    if (p < 0) p = plots_->add_plot(title, {});
    plots_->set_series(p, std::move(s));
  };
  put(kCountPlot, std::move(count));
  put(kTimePlot, std::move(time));
  if (!chi.t_us.empty()) put(kChiPlot, std::move(chi));
  const auto& cm = job_->class_metrics();
  class_table_->setVisible(!cm.empty());
  class_table_->setRowCount(static_cast<int>(cm.size()));
  QStringList header{"class"};
  for (double t : DetectionJob::class_thresholds()) header << QString("AP@%1").arg(t);
  header << "COCO AP";
  class_table_->setColumnCount(header.size());
  class_table_->setHorizontalHeaderLabels(header);
  for (size_t i = 0; i < cm.size(); ++i) {
    const int r = static_cast<int>(i);
    class_table_->setItem(r, 0, new QTableWidgetItem(cm[i].label));
    for (size_t t = 0; t < cm[i].ap_at.size(); ++t)
      class_table_->setItem(r, static_cast<int>(t) + 1, new QTableWidgetItem(QString::number(cm[i].ap_at[t], 'f', 3)));
    class_table_->setItem(r, header.size() - 1, new QTableWidgetItem(QString::number(cm[i].coco_ap, 'f', 3)));
  }
  class_table_->resizeColumnsToContents();
  table_->setRowCount(static_cast<int>(job_->metrics().size()));
  for (size_t i = 0; i < job_->metrics().size(); ++i) {
    const auto& m = job_->metrics()[i];
    table_->setItem(static_cast<int>(i), 0, new QTableWidgetItem(m.name));
    table_->setItem(static_cast<int>(i), 1, new QTableWidgetItem(QString::number(m.value, 'g', 4)));
  }
  result_->setText(message);
  show_range_result(time_us_);
}

void DetectionPanel::show_range_result(qint64 t_us) {
  const auto& windows = job_->windows();
  if (windows.empty() || at_playhead_->isChecked()) return;
  // The window holding t: the first whose end is after t.
  auto it = std::upper_bound(windows.begin(), windows.end(), t_us,
                             [](qint64 t, const DetectionWindow& w) { return t < w.t1_us; });
  if (it == windows.end() || it->t0_us > t_us) {
    emit overlay_changed(std::nullopt);
    return;
  }
  DetectionOverlay o{it->boxes, DetectionMethodName(range_method_), QImage()};
  for (const ClassifiedBox& c : it->rgb)
    o.rgb_classified.push_back({c.box, QString("%1 %2").arg(c.label).arg(c.score, 0, 'f', 2), -1, QColor(255, 96, 64)});
  if (range_method_ != DetectionMethod::kDbscan && !it->boxes.empty()) {
    // The obstacle's trail: the box centres of the windows of the last 300 ms
    // that found it, without a gap of more than 50 ms; its velocity from the
    // trail's ends.
    for (auto w = std::make_reverse_iterator(it + 1); w != windows.rend(); ++w) {
      if (w->t1_us < it->t1_us - 300000) break;
      if (w->boxes.empty()) continue;
      if (!o.trail_t_us.empty() && o.trail_t_us.back() - w->t1_us > 50000) break;
      o.trail.push_back(w->boxes.front().center());
      o.trail_t_us.push_back(w->t1_us);
    }
    std::reverse(o.trail.begin(), o.trail.end());
    std::reverse(o.trail_t_us.begin(), o.trail_t_us.end());
    if (o.trail.size() >= 2) {
      const double dt = (o.trail_t_us.back() - o.trail_t_us.front()) * 1e-6;
      if (dt > 0) o.velocity_px_s = (o.trail.back() - o.trail.front()) / dt;
    }
  }
  emit overlay_changed(o);
}

}  // namespace saccade::app
