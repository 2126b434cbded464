#include "app/gui/ttc_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFormLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <QTextStream>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>

#include "app/gui/sequence_views.h"
#include "app/gui/ttc_job.h"
#include "widgets/plot_panel.h"

namespace saccade::app {

namespace {

const char* kTtcPlot = "Time to collision";
const char* kContrastPlot = "IWE contrast";

QColor MethodColor(const QString& m) {
  static const std::map<QString, QColor> colors = {
      {"ettc", QColor(255, 170, 60)},          {"ettc-cmax", QColor(90, 170, 255)},
      {"cmax-affine", QColor(220, 110, 220)},  {"cmax-tv-affine", QColor(120, 220, 230)},
      {"scaling", QColor(230, 230, 120)},      {"rgb-foe", QColor(240, 100, 100)}};
  const auto it = colors.find(m);
  return it == colors.end() ? QColor(200, 200, 200) : it->second;
}

}  // namespace

TtcPanel::TtcPanel(widgets::PlotPanel* plots, QWidget* parent)
    : QWidget(parent), plots_(plots), job_(new TtcJob(this)) {
  auto* layout = new QVBoxLayout(this);
  auto* title = new QLabel("<b>Time to collision</b>", this);
  layout->addWidget(title);
  auto* form = new QFormLayout();
  method_ = new QComboBox(this);
  for (ttc::TtcMethod m : ttc::AllTtcMethods()) method_->addItem(ttc::TtcMethodName(m), static_cast<int>(m));
  method_->setToolTip("ettc: paper 000 (linear solve + LTS registration); ettc-cmax: ettc then CMax; cmax-*: "
                      "contrast maximisation from zero; scaling: divergence about the optical axis; rgb-foe: RGB frames");
  form->addRow("Method", method_);
  window_kind_ = new QComboBox(this);
  window_kind_->addItems({"box growth (px)", "events", "duration (ms)"});
  window_value_ = new QDoubleSpinBox(this);
  window_value_->setDecimals(0);
  window_value_->setRange(1, 1e7);
  window_value_->setValue(40);
  connect(window_kind_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int k) {
    window_value_->setValue(k == 0 ? 40 : k == 1 ? 200000 : 200);
  });
  auto* win = new QHBoxLayout();
  win->addWidget(window_kind_);
  win->addWidget(window_value_);
  form->addRow("Window", win);
  step_ms_ = new QDoubleSpinBox(this);
  step_ms_->setRange(1, 10000);
  step_ms_->setDecimals(0);
  step_ms_->setValue(50);
  step_ms_->setSuffix(" ms");
  form->addRow("Step", step_ms_);
  target_kind_ = new QComboBox(this);
  target_kind_->addItems({"ground-truth track", "fixed box"});
  fixed_box_ = new QLineEdit(this);
  fixed_box_->setPlaceholderText("x0,y0,x1,y1 (empty: whole sensor)");
  fixed_box_->setToolTip("Target box in event-camera pixels; left empty, the whole sensor is the target");
  fixed_box_->setEnabled(false);
  connect(target_kind_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int k) { fixed_box_->setEnabled(k == 1); });
  form->addRow("Target", target_kind_);
  form->addRow("", fixed_box_);
  layout->addLayout(form);

  // Two columns, so that the form fits a narrow dock without cutting a word.
  auto* buttons = new QGridLayout();
  run_ = new QPushButton("Run over range", this);
  run_->setShortcut(QKeySequence("Ctrl+R"));
  run_->setToolTip("Estimate over the in/out range (or the whole sequence) in the background (Ctrl+R)");
  compare_ = new QPushButton("Compare methods", this);
  compare_->setToolTip("Run every method over the range and fill the table");
  cancel_ = new QPushButton("Cancel", this);
  cancel_->setEnabled(false);
  buttons->addWidget(run_, 0, 0);
  buttons->addWidget(compare_, 0, 1);
  buttons->addWidget(cancel_, 1, 0);
  layout->addLayout(buttons);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setTextVisible(true);
  progress_->hide();
  layout->addWidget(progress_);
  at_playhead_ = new QCheckBox("Estimate at playhead (while scrubbing)", this);
  layout->addWidget(at_playhead_);
  result_ = new QLabel("", this);
  result_->setWordWrap(true);
  result_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(result_);
  run_at_time_ = new QLabel("", this);
  run_at_time_->setObjectName("ttc-run-at-time");
  run_at_time_->setWordWrap(true);
  run_at_time_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  run_at_time_->setToolTip("The range run's estimate that the TTC plot shows at the playhead; why, where there is none");
  layout->addWidget(run_at_time_);
  auto* iwe = new QHBoxLayout();
  iwe_before_ = new QLabel(this);
  iwe_after_ = new QLabel(this);
  for (QLabel* l : {iwe_before_, iwe_after_}) {
    l->setMinimumSize(110, 80);
    l->setAlignment(Qt::AlignCenter);
    l->setStyleSheet("background: #111722; color: #8a96ad;");
  }
  iwe_before_->setToolTip("Events of the window, unwarped");
  iwe_after_->setToolTip("Image of warped events with the estimate: sharp edges mean a good fit");
  iwe->addWidget(iwe_before_);
  iwe->addWidget(iwe_after_);
  layout->addLayout(iwe);
  table_ = new QTableWidget(0, 6, this);
  table_->setHorizontalHeaderLabels({"method", "estimates", "compared", "e_TTC %", "median %", "runtime ms"});
  table_->horizontalHeaderItem(2)->setToolTip(
      "Estimates in e_TTC; in brackets those left out: no finite TTC estimate / no finite ground truth");
  // Columns as wide as their headers and values (the table scrolls sideways in a
  // narrow dock), never squeezed until the headers are cut.
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->verticalHeader()->hide();
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setMinimumHeight(120);
  layout->addWidget(table_);
  auto* exports = new QHBoxLayout();
  export_csv_ = new QPushButton("Export CSV...", this);
  export_md_ = new QPushButton("Export Markdown...", this);
  export_csv_->setEnabled(false);
  export_md_->setEnabled(false);
  exports->addWidget(export_csv_);
  exports->addWidget(export_md_);
  layout->addLayout(exports);
  layout->addStretch(1);

  live_plot_timer_ = new QTimer(this);
  live_plot_timer_->setSingleShot(true);
  live_plot_timer_->setInterval(100);
  connect(live_plot_timer_, &QTimer::timeout, this, &TtcPanel::update_live_plots);
  playhead_timer_ = new QTimer(this);
  playhead_timer_->setSingleShot(true);
  playhead_timer_->setInterval(120);
  connect(playhead_timer_, &QTimer::timeout, this, &TtcPanel::request_playhead);
  connect(run_, &QPushButton::clicked, this, &TtcPanel::run_range);
  connect(compare_, &QPushButton::clicked, this, &TtcPanel::compare_methods);
  connect(cancel_, &QPushButton::clicked, job_, &TtcJob::cancel);
  connect(export_csv_, &QPushButton::clicked, this, [this] { export_table(false); });
  connect(export_md_, &QPushButton::clicked, this, [this] { export_table(true); });
  connect(at_playhead_, &QCheckBox::toggled, this, [this](bool on) {
    if (on) playhead_timer_->start();
    else emit overlay_changed(std::nullopt);
  });
  connect(job_, &TtcJob::estimated, this, &TtcPanel::on_estimate);
  connect(job_, &TtcJob::finished, this, &TtcPanel::on_finished);
  connect(job_, &TtcJob::progress, this, [this](double f, const QString& m) {
    progress_->setValue(static_cast<int>(1000 * f));
    progress_->setFormat(m + "  %p%");
  });
  connect(job_, &TtcJob::playhead_estimate, this, [this](qint64 t, double ttc_s, double contrast, bool valid) {
    if (live_mode_) add_live_estimate(t, ttc_s, contrast, valid);
  });
  connect(job_, &TtcJob::playhead_result, this,
          [this](qint64 t_us, const QString& text, const QImage& before, const QImage& after, const QPointF& foe_ev,
                 const QPointF& foe_rgb, const QRectF& region, const QString& label, const QVector<double>& a) {
            result_->setText(text);
            // Live estimates without images keep the last ones as insets.
            const bool fresh = !before.isNull();
            if (fresh) {
              last_before_ = before;
              last_after_ = after;
            }
            if (at_playhead_->isChecked() && (fresh || (live_mode_ && !last_before_.isNull()))) {
              TtcOverlay o{foe_ev, foe_rgb, region, last_before_, last_after_, label};
              if (a.size() == 3) o.a = std::array<double, 3>{a[0], a[1], a[2]};
              emit overlay_changed(o);
            }
            const auto fit = [](QLabel* l, const QImage& img) {
              if (img.isNull()) l->clear();
              else l->setPixmap(QPixmap::fromImage(img).scaled(l->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
            };
            if (fresh || !live_mode_) {
              fit(iwe_before_, before);
              fit(iwe_after_, after);
            }
            emit playhead_shown(t_us);
            if (playhead_pending_) {
              playhead_pending_ = false;
              playhead_timer_->start();
            }
          });
  setEnabled(false);
}

TtcPanel::~TtcPanel() = default;

void TtcPanel::set_sequence(std::shared_ptr<Sequence> seq) {
  job_->cancel();
  seq_ = std::move(seq);
  ttc_ceiling_ = seq_ ? TtcPlotCeiling(*seq_) : 10.0;
  live_.clear();
  live_at_ = Live();
  run_at_time_->clear();
  run_at_time_->hide();
  table_->setRowCount(0);
  export_csv_->setEnabled(false);
  export_md_->setEnabled(false);
  result_->clear();
  iwe_before_->clear();
  iwe_after_->clear();
  emit overlay_changed(std::nullopt);
  setEnabled(seq_ != nullptr);
  if (!seq_) return;
  from_us_ = seq_->events->info.t_first_us;
  to_us_ = seq_->events->info.t_last_us + 1;
  if (seq_->gt_boxes.empty()) target_kind_->setCurrentIndex(1);
}

void TtcPanel::set_time(qint64 t_us) {
  time_us_ = t_us;
  // Scrubbing: once the playhead rests (the timer restarts). Live: throttled, so
  // that a playhead moving every frame still gets estimates.
  if (at_playhead_->isChecked() && !(live_mode_ && playhead_timer_->isActive())) playhead_timer_->start();
  show_run_at_time();
}

void TtcPanel::show_run_at_time() {
  QStringList lines;
  if (!job_->running()) {
    // An estimate stands until the next one, two steps at most (as the plot draws it).
    const qint64 age = 2 * static_cast<qint64>(step_ms_->value()) * 1000;
    for (const auto& row : job_->table()) {
      const QString m = QString::fromStdString(row.method);
      const QString line = RunEstimateAt(m, job_->estimates(m), time_us_, age);
      if (!line.isEmpty()) lines << line;
    }
  }
  run_at_time_->setText(lines.join("\n"));
  run_at_time_->setVisible(!lines.isEmpty());
}

void TtcPanel::set_range(qint64 from_us, qint64 to_us) {
  from_us_ = from_us;
  to_us_ = to_us;
}

void TtcPanel::set_events_per_estimate(int events) {
  window_kind_->setCurrentIndex(1);
  window_value_->setValue(events);
}

void TtcPanel::set_method(ttc::TtcMethod m) { method_->setCurrentIndex(method_->findData(static_cast<int>(m))); }
void TtcPanel::set_fixed_box(int x0, int y0, int x1, int y1) {
  target_kind_->setCurrentIndex(1);
  fixed_box_->setText(QString("%1,%2,%3,%4").arg(x0).arg(y0).arg(x1).arg(y1));
}

QString TtcPanel::fixed_box() const { return fixed_box_->text(); }

bool TtcPanel::targets_fixed_box() const { return target_kind_->currentIndex() == 1; }

void TtcPanel::set_at_playhead(bool on) { at_playhead_->setChecked(on); }
bool TtcPanel::at_playhead() const { return at_playhead_->isChecked(); }

void TtcPanel::set_live(bool on) {
  live_mode_ = on;
  // A fixed box does not grow: windows by box growth would reach back seconds
  // for every estimate. Live, they are counted in events instead (and said so).
  if (on && targets_fixed_box() && window_kind_->currentIndex() == 0) {
    set_events_per_estimate(100000);
    result_->setText("Live: windows of 100 000 events (a fixed box does not grow)");
  }
  // Between the end of one estimate and the next request: leaves the cores to the
  // decoding and drawing while keeping estimates closer than 100 ms of data at 1x.
  playhead_timer_->setInterval(on ? 2 : 120);
  if (on && at_playhead_->isChecked()) playhead_timer_->start();
}

void TtcPanel::add_live_estimate(qint64 t_us, double ttc_s, double contrast, bool valid) {
  if (!live_at_.t.empty() && t_us <= live_at_.t.back()) return;  // the playhead was moved back meanwhile
  live_at_.t.push_back(t_us);
  live_at_.ttc.push_back(valid && std::isfinite(ttc_s) ? std::min(ttc_s, ttc_ceiling_) : std::nan(""));
  live_at_.contrast.push_back(valid ? contrast : std::nan(""));
  // The plots follow at most ten times a second (each update redraws them).
  if (!live_plot_timer_->isActive()) live_plot_timer_->start();
}

void TtcPanel::update_live_plots() {
  if (live_at_.t.empty()) return;
  const QString name = QString(ttc::TtcMethodName(options().method)) + " live";
  int p = plots_->find_plot(kTtcPlot);
  if (p < 0) p = plots_->add_plot(kTtcPlot, {});
  plots_->set_series(p, {"TTC " + name, "s", QColor(255, 214, 80), live_at_.t, live_at_.ttc});
  int c = plots_->find_plot(kContrastPlot);
  if (c < 0) c = plots_->add_plot(kContrastPlot, {});
  plots_->set_series(c, {"contrast " + name, "", QColor(255, 214, 80), live_at_.t, live_at_.contrast});
}

ttc::TtcRunOptions TtcPanel::options() const {
  ttc::TtcRunOptions o;
  o.method = static_cast<ttc::TtcMethod>(method_->currentData().toInt());
  const double v = window_value_->value();
  switch (window_kind_->currentIndex()) {
    case 0: o.growth_px = v; break;
    case 1: o.events_per_estimate = static_cast<size_t>(v); break;
    default: o.window_us = static_cast<int64_t>(v * 1000); break;
  }
  o.step_us = static_cast<int64_t>(step_ms_->value() * 1000);
  return o;
}

ttc::TargetChoice TtcPanel::target(QString* error) const {
  ttc::TargetChoice t;
  if (target_kind_->currentIndex() == 1) {
    const std::string text = fixed_box_->text().trimmed().toStdString();
    if (text.empty() && seq_ && seq_->events) {  // the whole sensor, as saccade-cli ttc --single without a box
      const auto& info = seq_->events->info;
      t.fixed_box = ttc::Rect{0, 0, static_cast<double>(info.width), static_cast<double>(info.height)};
      return t;
    }
    auto r = ttc::ParseRect(text);
    if (r.ok()) t.fixed_box = *r;
    else if (error) *error = QString::fromStdString(r.status().message());
  }
  return t;
}

void TtcPanel::run_range() { start({static_cast<ttc::TtcMethod>(method_->currentData().toInt())}); }

void TtcPanel::compare_methods() { start(ttc::AllTtcMethods()); }

void TtcPanel::start(std::vector<ttc::TtcMethod> methods) {
  if (!seq_) return;
  QString error;
  const ttc::TargetChoice t = target(&error);
  if (!error.isEmpty()) {
    result_->setText("Target: " + error);
    return;
  }
  // Clear the previous curves of these methods.
  for (ttc::TtcMethod m : methods) {
    const QString name = ttc::TtcMethodName(m);
    live_.erase(name);
    for (const char* plot : {kTtcPlot, kContrastPlot}) {
      const int p = plots_->find_plot(plot);
      if (p >= 0) plots_->remove_series(p, (plot == kTtcPlot ? "TTC " : "contrast ") + name);
    }
  }
  run_->setEnabled(false);
  compare_->setEnabled(false);
  cancel_->setEnabled(true);
  progress_->setValue(0);
  progress_->show();
  result_->setText(methods.size() > 1 ? "Comparing the methods..." : "Running " + QString(ttc::TtcMethodName(methods[0])) + "...");
  job_->run_range(seq_, t, options(), methods, from_us_, to_us_, frames_shift_us_);
}

void TtcPanel::on_estimate(const QString& method, qint64 t_us, double ttc_s, double contrast, bool valid) {
  Live& l = live_[method];
  l.t.push_back(t_us);
  // Plots show estimates up to the ground truth's ceiling; fallbacks are kept as the previous value.
  l.ttc.push_back(std::isfinite(ttc_s) ? std::min(ttc_s, ttc_ceiling_) : std::nan(""));
  l.contrast.push_back(valid ? contrast : std::nan(""));
  int p = plots_->find_plot(kTtcPlot);
  if (p < 0) p = plots_->add_plot(kTtcPlot, {});
  plots_->set_series(p, {"TTC " + method, "s", MethodColor(method), l.t, l.ttc});
  int c = plots_->find_plot(kContrastPlot);
  if (c < 0) c = plots_->add_plot(kContrastPlot, {});
  plots_->set_series(c, {"contrast " + method, "", MethodColor(method), l.t, l.contrast});
}

void TtcPanel::on_finished(bool ok, const QString& message) {
  show_run_at_time();  // the job stored each method's results before it finished
  run_->setEnabled(true);
  compare_->setEnabled(true);
  cancel_->setEnabled(false);
  progress_->hide();
  const auto& rows = job_->table();
  table_->setRowCount(static_cast<int>(rows.size()));
  const auto num = [](double v, int d) { return std::isfinite(v) ? QString::number(v, 'f', d) : QString("-"); };
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const int row = static_cast<int>(i);
    table_->setItem(row, 0, new QTableWidgetItem(QString::fromStdString(r.method)));
    auto* counts = new QTableWidgetItem(QString("%1 (%2)").arg(r.estimates).arg(r.valid));
    if (!r.reasons.empty())
      counts->setToolTip(QString("%1 invalid; most often: %2")
                             .arg(r.estimates - r.valid)
                             .arg(QString::fromStdString(r.reasons.front().first)));
    table_->setItem(row, 1, counts);
    auto* compared = new QTableWidgetItem(
        QString("%1 (%2 / %3)").arg(r.error.compared).arg(r.error.unestimated).arg(r.error.no_ground_truth));
    compared->setToolTip(QString("%1 left out of e_TTC: %2 without a finite TTC estimate, %3 without a finite "
                                 "ground truth")
                             .arg(r.error.unestimated + r.error.no_ground_truth)
                             .arg(r.error.unestimated)
                             .arg(r.error.no_ground_truth));
    table_->setItem(row, 2, compared);
    table_->setItem(row, 3, new QTableWidgetItem(num(r.error.mean_percent, 2)));
    table_->setItem(row, 4, new QTableWidgetItem(num(r.error.median_percent, 2)));
    table_->setItem(row, 5, new QTableWidgetItem(num(r.runtime.median_ms, 1)));
  }
  export_csv_->setEnabled(!rows.empty());
  export_md_->setEnabled(!rows.empty());
  QString text = ok ? "Done." : "Stopped: " + message;
  if (ok && rows.size() == 1 && std::isfinite(rows[0].error.mean_percent))
    text = QString("%1: %2 estimates, e_TTC %3 %, median runtime %4 ms")
               .arg(QString::fromStdString(rows[0].method))
               .arg(rows[0].estimates)
               .arg(rows[0].error.mean_percent, 0, 'f', 2)
               .arg(rows[0].runtime.median_ms, 0, 'f', 1);
  // An invalid estimate says why: the most frequent reason of each method that had some.
  for (const auto& r : rows)
    if (ok && !r.reasons.empty())
      text += QString("\n%1: %2 of %3 invalid, most often: %4")
                  .arg(QString::fromStdString(r.method))
                  .arg(r.estimates - r.valid)
                  .arg(r.estimates)
                  .arg(QString::fromStdString(r.reasons.front().first));
  result_->setText(text);
  emit status(text.section('\n', 0, 0));
}

QString TtcPanel::table_csv() const { return QString::fromStdString(ttc::AblationCsv(job_->table())); }
QString TtcPanel::table_markdown() const { return QString::fromStdString(ttc::AblationMarkdown(job_->table())); }

void TtcPanel::export_table(bool markdown) {
  const QString path = QFileDialog::getSaveFileName(this, "Export the method table", markdown ? "ttc-methods.md" : "ttc-methods.csv",
                                                    markdown ? "Markdown (*.md)" : "CSV (*.csv)");
  if (path.isEmpty()) return;
  QFile f(path);
  if (!f.open(QIODevice::WriteOnly | QIODevice::Text)) {
    result_->setText("Cannot write " + path);
    return;
  }
  QTextStream(&f) << (markdown ? table_markdown() : table_csv());
  emit status("Wrote " + path);
}

void TtcPanel::request_playhead() {
  if (!seq_ || !at_playhead_->isChecked()) return;
  if (job_->running()) {
    playhead_pending_ = true;  // run again once the current estimate is back
    return;
  }
  QString error;
  const ttc::TargetChoice t = target(&error);
  if (!error.isEmpty()) {
    result_->setText("Target: " + error);
    return;
  }
  // Live: the IWE insets are refreshed a few times a second, the estimate every time.
  const bool images = !live_mode_ || !images_clock_.isValid() || images_clock_.elapsed() >= 250;
  if (images) images_clock_.start();
  // Live: the newest window there is (fresher than the last frame's playhead).
  qint64 at = time_us_;
  if (live_mode_ && !seq_->events->events.empty()) at = std::max<qint64>(at, seq_->events->events.span().back().t_us);
  job_->run_at(seq_, t, options(), at, frames_shift_us_, images);
}

}  // namespace saccade::app
