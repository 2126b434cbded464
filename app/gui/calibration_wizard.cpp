#include "app/gui/calibration_wizard.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <QSpinBox>
#include <QSplitter>
#include <QStackedWidget>
#include <QTextStream>
#include <QVBoxLayout>

#include "app/gui/calibration_results.h"
#include "app/gui/calibration_verify.h"
#include "app/gui/sequence_views.h"
#include "calibration/rig_files.h"
#include "engine/session/sequence.h"
#include "widgets/corner_gallery.h"
#include "widgets/image_view.h"
#include "widgets/pattern_window.h"

namespace saccade::app {

namespace {

QLabel* Help(const QString& text, QWidget* parent) {
  auto* l = new QLabel(text, parent);
  l->setWordWrap(true);
  l->setTextFormat(Qt::RichText);
  return l;
}

QSpinBox* Spin(int lo, int hi, int value, QWidget* parent, const QString& suffix = QString()) {
  auto* s = new QSpinBox(parent);
  s->setRange(lo, hi);
  s->setValue(value);
  s->setSuffix(suffix);
  return s;
}

// A line edit with a Browse button that asks for a file or a folder.
QWidget* PathRow(QLineEdit* edit, bool folder, const QString& filter, QWidget* parent) {
  auto* w = new QWidget(parent);
  auto* l = new QHBoxLayout(w);
  l->setContentsMargins(0, 0, 0, 0);
  l->addWidget(edit, 1);
  auto* b = new QPushButton("Browse...", w);
  l->addWidget(b);
  QObject::connect(b, &QPushButton::clicked, w, [edit, folder, filter, w] {
    const QString start = QFileInfo(edit->text()).absolutePath();
    const QString p = folder ? QFileDialog::getExistingDirectory(w, "Frames folder", start)
                             : QFileDialog::getOpenFileName(w, "Recording", start, filter);
    if (!p.isEmpty()) edit->setText(p);
  });
  return w;
}

// A wizard page: its heading and help text on top, the returned layout for the rest.
QVBoxLayout* Page(QWidget* page, const QString& title, const QString& help) {
  auto* l = new QVBoxLayout(page);
  l->addWidget(Help("<h3>" + title + "</h3>" + help, page));
  return l;
}

}  // namespace

QString CalibrationWizard::StepName(Step s) {
  switch (s) {
    case kPattern:
      return "1  Pattern";
    case kRecordings:
      return "2  Recordings";
    case kPoses:
      return "3  Poses";
    case kCalibrate:
      return "4  Calibrate";
    case kResults:
      return "5  Results";
    case kVerify:
      return "6  Verify";
    case kExport:
      return "7  Export";
    default:
      return {};
  }
}

CalibrationWizard::CalibrationWizard(QWidget* parent) : QWidget(parent) {
  setObjectName("CalibrationWizard");
  job_ = new CalibrationJob(this);
  auto* outer = new QVBoxLayout(this);
  auto* body = new QHBoxLayout;
  steps_ = new QListWidget(this);
  steps_->setObjectName("CalibrationSteps");
  steps_->setMaximumWidth(150);
  for (int s = 0; s < kStepCount; ++s) steps_->addItem(StepName(static_cast<Step>(s)));
  body->addWidget(steps_);
  pages_ = new QStackedWidget(this);
  pages_->addWidget(build_pattern_page());
  pages_->addWidget(build_recordings_page());
  pages_->addWidget(build_poses_page());
  pages_->addWidget(build_calibrate_page());
  results_ = new CalibrationResults(this);
  pages_->addWidget(results_);
  verify_ = new CalibrationVerify(this);
  pages_->addWidget(verify_);
  pages_->addWidget(build_export_page());
  body->addWidget(pages_, 1);
  outer->addLayout(body, 1);
  auto* bar = new QHBoxLayout;
  message_label_ = new QLabel(this);
  message_label_->setObjectName("CalibrationMessage");
  message_label_->setWordWrap(true);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setMaximumWidth(220);
  progress_->hide();
  cancel_ = new QPushButton("Cancel", this);
  cancel_->hide();
  back_ = new QPushButton("< Back", this);
  next_ = new QPushButton("Next >", this);
  bar->addWidget(message_label_, 1);
  bar->addWidget(progress_);
  bar->addWidget(cancel_);
  bar->addWidget(back_);
  bar->addWidget(next_);
  outer->addLayout(bar);

  connect(steps_, &QListWidget::currentRowChanged, this, [this](int r) {
    if (r >= 0) pages_->setCurrentIndex(r);
    update_nav();
  });
  connect(back_, &QPushButton::clicked, this,
          [this] { go_to(static_cast<Step>(std::max(0, step() - 1))); });
  connect(next_, &QPushButton::clicked, this,
          [this] { go_to(static_cast<Step>(std::min(kStepCount - 1, step() + 1))); });
  connect(cancel_, &QPushButton::clicked, job_, &CalibrationJob::cancel);
  connect(job_, &CalibrationJob::progress, this, [this](double f, const QString& stage) {
    progress_->setValue(static_cast<int>(f * 1000));
    progress_->setFormat(stage + " %p%");
  });
  connect(job_, &CalibrationJob::extracted, this, &CalibrationWizard::on_extracted);
  connect(job_, &CalibrationJob::calibrated, this, &CalibrationWizard::on_calibrated);
  connect(results_, &CalibrationResults::exclude_requested, this,
          &CalibrationWizard::exclude_and_recalibrate);
  go_to(kPattern);
}

CalibrationWizard::~CalibrationWizard() {
  if (pattern_) pattern_->close();
  delete pattern_;
}

QWidget* CalibrationWizard::build_pattern_page() {
  auto* w = new QWidget(this);
  auto* l = Page(
      w, "Record the blinking pattern",
      "An event camera sees only what changes, so the board "
      "<b>flashes</b>: it alternates with a white screen, each for half the period. Show it full "
      "screen "
      "on a monitor, hold the rig <b>still</b> for a second or more at each of 15-25 poses "
      "(tilted, "
      "near and far, the board in every part of both images), and record both cameras. Measure one "
      "square on the screen: that is the square size of step 2.");
  auto* form = new QFormLayout;
  squares_x_ = Spin(3, 40, 10, w, " squares");
  squares_y_ = Spin(3, 40, 7, w, " squares");
  square_px_ = Spin(8, 400, 80, w, " px");
  period_ms_ = Spin(4, 2000, 100, w, " ms");
  period_ms_->setToolTip(
      "Board for half the period, white for the other half; at least four monitor refreshes");
  monitor_ = new QComboBox(w);
  for (QScreen* s : QGuiApplication::screens())
    monitor_->addItem(QString("%1 (%2x%3, %4 Hz)")
                          .arg(s->name())
                          .arg(s->geometry().width())
                          .arg(s->geometry().height())
                          .arg(s->refreshRate(), 0, 'f', 0));
  form->addRow("Across", squares_x_);
  form->addRow("Down", squares_y_);
  form->addRow("Square", square_px_);
  form->addRow("Period", period_ms_);
  form->addRow("Monitor", monitor_);
  l->addLayout(form);
  auto* show = new QPushButton("Show the pattern (full screen; Esc closes)", w);
  show->setObjectName("ShowPattern");
  connect(show, &QPushButton::clicked, this, [this] { show_pattern(); });
  l->addWidget(show);
  l->addStretch();
  return w;
}

widgets::PatternWindow* CalibrationWizard::show_pattern() {
  if (!pattern_) pattern_ = new widgets::PatternWindow(nullptr);
  widgets::PatternWindow::Pattern p;
  p.squares_x = squares_x_->value();
  p.squares_y = squares_y_->value();
  p.square_px = square_px_->value();
  p.period_ms = period_ms_->value();
  pattern_->set_pattern(p);
  const auto screens = QGuiApplication::screens();
  QScreen* s = monitor_->currentIndex() >= 0 && monitor_->currentIndex() < screens.size()
                   ? screens[monitor_->currentIndex()]
                   : nullptr;
  pattern_->show_on(s, interactive_);
  const QString warn = pattern_->warning_text();
  say(warn.isEmpty() ? "Pattern shown: " + pattern_->info_text() : warn, !warn.isEmpty());
  return pattern_;
}

QWidget* CalibrationWizard::build_recordings_page() {
  auto* w = new QWidget(this);
  auto* l = Page(w, "The two recordings",
                 "The event recording and the RGB frames (a video or an image folder "
                 "with timestamps) of the blinking pattern, and the board as it was shown. A "
                 "session written by "
                 "the <i>calibration-rig</i> scenario fills all of this in. Leave the RGB frames "
                 "empty to calibrate the event camera alone.");
  auto* form = new QFormLayout;
  events_path_ = new QLineEdit(w);
  events_path_->setObjectName("CalibrationEvents");
  frames_path_ = new QLineEdit(w);
  frames_path_->setObjectName("CalibrationFrames");
  frames_path_->setPlaceholderText("empty to calibrate the event camera alone");
  form->addRow(
      "Events",
      PathRow(events_path_, false,
              "Event recordings (*.raw *.dat *.aedat *.aedat4 *.h5 *.hdf5 *.sxc *.txt *.csv *.npy)", w));
  form->addRow("RGB frames", PathRow(frames_path_, true, QString(), w));
  inner_cols_ = Spin(2, 40, 9, w, " inner corners across");
  inner_rows_ = Spin(2, 40, 6, w, " inner corners down");
  square_m_ = new QDoubleSpinBox(w);
  square_m_->setDecimals(5);
  square_m_->setRange(0.0001, 10);
  square_m_->setValue(0.025);
  square_m_->setSuffix(" m");
  blink_us_ = Spin(1000, 5000000, 10000, w, " us");
  detector_ = new QComboBox(w);
  detector_->addItems(
      {"auto (sector-based, then classic)", "sector-based", "classic + cornerSubPix"});
  form->addRow("Board", inner_cols_);
  form->addRow("", inner_rows_);
  form->addRow("Square side", square_m_);
  form->addRow("Blink period", blink_us_);
  form->addRow("Corner detector", detector_);
  l->addLayout(form);
  auto* go = new QPushButton("Find the poses", w);
  go->setObjectName("ExtractPoses");
  connect(go, &QPushButton::clicked, this, &CalibrationWizard::extract);
  l->addWidget(go);
  l->addStretch();
  return w;
}

QWidget* CalibrationWizard::build_poses_page() {
  auto* w = new QWidget(this);
  auto* l = Page(w, "Poses",
                 "Each still interval of the rig gives one pose: the event camera's view of the "
                 "blinking board (left) and the sharpest RGB frame of the interval (right), with "
                 "their corners. "
                 "Frames caught while the rig moved are not used. Uncheck a pose to leave it out; "
                 "double-click "
                 "to look at it. If the RGB frames are late or early, set their offset and find "
                 "the poses again.");
  auto* row = new QHBoxLayout;
  offset_us_ = Spin(-10000000, 10000000, 0, w, " us");
  offset_us_->setObjectName("CalibrationOffset");
  offset_us_->setToolTip("Added to the RGB timestamps to put them on the event camera's clock");
  auto* again = new QPushButton("Find again", w);
  connect(again, &QPushButton::clicked, this, &CalibrationWizard::extract);
  row->addWidget(new QLabel("RGB time offset", w));
  row->addWidget(offset_us_);
  row->addWidget(again);
  // The offset the blink gives, once the poses are found; "Use" pairs the frames with it.
  measured_offset_ = new QLabel(w);
  measured_offset_->setObjectName("CalibrationMeasuredOffset");
  measured_offset_->hide();
  use_offset_ = new QPushButton("Use", w);
  use_offset_->setObjectName("CalibrationUseOffset");
  use_offset_->setToolTip("Pair the RGB frames with the measured offset and find the poses again");
  use_offset_->hide();
  connect(use_offset_, &QPushButton::clicked, this, [this] {
    if (!job_->has_poses() || !job_->poses().time_offset) return;
    offset_us_->setValue(static_cast<int>(job_->poses().time_offset->offset_us));
    extract();
  });
  row->addWidget(measured_offset_);
  row->addWidget(use_offset_);
  row->addStretch();
  poses_summary_ = new QLabel("No poses yet: find them in step 2.", w);
  poses_summary_->setObjectName("PosesSummary");
  row->addWidget(poses_summary_);
  l->addLayout(row);
  auto* split = new QSplitter(Qt::Vertical, w);
  gallery_ = new widgets::CornerGallery(split);
  preview_ = new widgets::ImageView(split);
  preview_->setObjectName("PosePreview");
  split->addWidget(gallery_);
  split->addWidget(preview_);
  split->setStretchFactor(0, 2);
  split->setStretchFactor(1, 1);
  l->addWidget(split, 1);
  auto* buttons = new QHBoxLayout;
  auto* all = new QPushButton("Include all", w);
  auto* none = new QPushButton("Exclude selected", w);
  auto* cal = new QPushButton("Calibrate with the checked poses", w);
  cal->setObjectName("CalibrateButton");
  buttons->addWidget(all);
  buttons->addWidget(none);
  buttons->addStretch();
  buttons->addWidget(cal);
  l->addLayout(buttons);
  connect(all, &QPushButton::clicked, this, [this] {
    for (int i = 0; i < static_cast<int>(gallery_->entry_count()); ++i)
      gallery_->set_included(i, true);
  });
  connect(none, &QPushButton::clicked, this, [this] {
    for (QListWidgetItem* it : gallery_->selectedItems())
      gallery_->set_included(gallery_->row(it), false);
  });
  connect(cal, &QPushButton::clicked, this, &CalibrationWizard::calibrate);
  const auto preview = [this](int i) {
    preview_->set_image(
        job_->has_poses() && i >= 0 && i < static_cast<int>(job_->poses().poses.size())
            ? widgets::CornerGallery::Compose(
                  ToQImage(job_->poses().event_views[static_cast<size_t>(i)]).copy(),
                  ToQImage(job_->poses().rgb_views[static_cast<size_t>(i)]).copy(), 480)
            : QImage());
    if (job_->has_poses() && i >= 0 && i < static_cast<int>(job_->poses().poses.size())) {
      const auto& p = job_->poses().poses[static_cast<size_t>(i)];
      preview_->set_caption(
          QString("%1: still %2-%3 ms, event view %4, RGB frame %5")
              .arg(QString::fromStdString(p.event.name))
              .arg(p.still.t0_us / 1000)
              .arg(p.still.t1_us / 1000)
              .arg(p.event.found ? QString::fromStdString(p.event.detector) : "no board")
              .arg(p.rgb.found ? QString("%1 (%2)")
                                     .arg(p.rgb_frame)
                                     .arg(QString::fromStdString(p.rgb.detector))
                               : "no board"));
    }
  };
  connect(gallery_, &widgets::CornerGallery::pose_activated, this, preview);
  connect(gallery_, &QListWidget::currentRowChanged, this, preview);
  connect(gallery_, &widgets::CornerGallery::inclusion_changed, this, [this] {
    if (!job_->has_poses()) return;
    size_t usable = 0;
    for (const auto& p : job_->poses().poses) usable += p.event.found && p.rgb.found;
    poses_summary_->setText(QString("%1 still poses, %2 with the board in both cameras, %3 checked")
                                .arg(job_->poses().poses.size())
                                .arg(usable)
                                .arg(gallery_->included_poses().size()));
  });
  return w;
}

QWidget* CalibrationWizard::build_calibrate_page() {
  auto* w = new QWidget(this);
  auto* l = Page(
      w, "Calibrate",
      "Each camera is calibrated on its own (OpenCV), then the pair: OpenCV's "
      "stereo calibration starts a joint refinement of both cameras, every pose and the extrinsics "
      "(Ceres, robust loss) when there are at least 10 pairs. It runs in the background.");
  auto* form = new QFormLayout;
  model_ = new QComboBox(w);
  model_->addItems({"pinhole + radial-tangential", "pinhole + equidistant (fisheye)"});
  fix_k3_ = new QCheckBox("Fix k3 (zero)", w);
  fix_aspect_ = new QCheckBox("Fix the aspect ratio fx / fy", w);
  zero_tangential_ = new QCheckBox("No tangential distortion", w);
  weight_views_ = new QCheckBox("Weight each view by its accuracy (joint refinement)", w);
  weight_views_->setChecked(true);
  weight_views_->setToolTip("Each pose's corners count by the inverse of their RMS in a first fit: noisy views "
                            "(a distant board) pull the result less. Off: every view counts alike.");
  // The fisheye model has no k3, aspect constraint or tangential terms to hold.
  const auto model_changed = [this](int index) {
    for (QCheckBox* b : {fix_k3_, fix_aspect_, zero_tangential_}) {
      b->setEnabled(index == 0);
      if (index != 0) b->setChecked(false);
    }
  };
  connect(model_, qOverload<int>(&QComboBox::currentIndexChanged), this, model_changed);
  model_->setObjectName("CalibrationModel");
  fix_k3_->setObjectName("CalibrationFixK3");
  form->addRow("Model", model_);
  form->addRow(fix_k3_);
  form->addRow(fix_aspect_);
  form->addRow(zero_tangential_);
  form->addRow(weight_views_);
  l->addLayout(form);
  auto* go = new QPushButton("Calibrate", w);
  connect(go, &QPushButton::clicked, this, &CalibrationWizard::calibrate);
  l->addWidget(go);
  log_ = new QPlainTextEdit(w);
  log_->setObjectName("CalibrationLog");
  log_->setReadOnly(true);
  l->addWidget(log_, 1);
  return w;
}

QWidget* CalibrationWizard::build_export_page() {
  auto* w = new QWidget(this);
  auto* l = Page(w, "Export",
                 "Write the rig for other tools: Saccade's rig JSON, OpenCV's stereo YAML "
                 "(M1 D1 M2 D2 R T E F) or a Kalibr camchain (T_cn_cnm1). Every format holds the "
                 "same transform, "
                 "x_rgb = R x_event + T. Attach it to the session to use it in every view.");
  auto* form = new QFormLayout;
  format_ = new QComboBox(w);
  format_->setObjectName("ExportFormat");
  format_->addItems(
      {"Saccade rig (.json)", "OpenCV stereo (.yml)", "Kalibr camchain (-camchain.yaml)"});
  export_path_ = new QLineEdit(w);
  export_path_->setObjectName("ExportPath");
  form->addRow("Format", format_);
  form->addRow("File", PathRow(export_path_, false, "Rig files (*.json *.yml *.yaml)", w));
  l->addLayout(form);
  export_note_ = new QLabel(w);
  export_note_->setObjectName("ExportFormatNote");
  export_note_->setWordWrap(true);
  l->addWidget(export_note_);
  auto* row = new QHBoxLayout;
  auto* save = new QPushButton("Export", w);
  auto* attach = new QPushButton("Attach to the session", w);
  attach->setObjectName("AttachRig");
  auto* load = new QPushButton("Verify a rig file...", w);
  load->setToolTip(
      "Read a rig (Saccade, OpenCV, Kalibr or MATLAB's stereoParameters JSON) to verify, export or "
      "attach it");
  row->addWidget(save);
  row->addWidget(attach);
  row->addWidget(load);
  connect(load, &QPushButton::clicked, this, [this] {
    const QString p = QFileDialog::getOpenFileName(this, "Rig file",
                                                   QFileInfo(export_path_->text()).absolutePath(),
                                                   "Rig files (*.json *.yml *.yaml)");
    if (p.isEmpty()) return;
    if (const Status st = load_rig(p); !st.ok()) say(QString::fromStdString(st.message()), true);
  });
  row->addStretch();
  l->addLayout(row);
  export_preview_ = new QPlainTextEdit(w);
  export_preview_->setReadOnly(true);
  export_preview_->setObjectName("ExportPreview");
  l->addWidget(export_preview_, 1);
  connect(format_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    update_export_note();
    QString p = export_path_->text();
    if (p.isEmpty()) return;
    const QString base =
        QFileInfo(p).absolutePath() + "/" + QFileInfo(p).completeBaseName().remove("-camchain");
    export_path_->setText(base + (i == 0 ? ".json" : i == 1 ? ".yml" : "-camchain.yaml"));
  });
  connect(save, &QPushButton::clicked, this, [this] {
    const Status st = export_rig(export_path_->text());
    if (!st.ok()) say(QString::fromStdString(st.message()), true);
  });
  connect(attach, &QPushButton::clicked, this, &CalibrationWizard::attach_to_session);
  return w;
}

void CalibrationWizard::set_sequence(std::shared_ptr<Sequence> seq) {
  seq_ = std::move(seq);
  verify_->set_sequence(seq_);
  if (!seq_) return;
  if (seq_->session) {
    const SessionFile& s = *seq_->session;
    events_path_->setText(QString::fromStdString(s.source("events")));
    frames_path_->setText(QString::fromStdString(s.source("frames")));
    const nlohmann::json& b = s.board;
    if (b.is_object()) {
      if (b.contains("inner_cols") && b["inner_cols"].is_number_integer())
        inner_cols_->setValue(b["inner_cols"].get<int>());
      if (b.contains("inner_rows") && b["inner_rows"].is_number_integer())
        inner_rows_->setValue(b["inner_rows"].get<int>());
      if (b.contains("square_m") && b["square_m"].is_number())
        square_m_->setValue(b["square_m"].get<double>());
      if (b.contains("blink_period_us") && b["blink_period_us"].is_number_integer())
        blink_us_->setValue(static_cast<int>(b["blink_period_us"].get<int64_t>()));
      rgb_exposure_us_ = b.contains("rgb_exposure_us") && b["rgb_exposure_us"].is_number_integer()
                             ? b["rgb_exposure_us"].get<int64_t>()
                             : 0;
      squares_x_->setValue(inner_cols_->value() + 1);
      squares_y_->setValue(inner_rows_->value() + 1);
      period_ms_->setValue(std::max(4, blink_us_->value() / 1000));
    }
    if (!s.folder.empty() && export_path_->text().isEmpty())
      export_path_->setText(QString::fromStdString(s.folder) + "/rig_calibrated.json");
  } else {
    events_path_->setText(QString::fromStdString(seq_->path));
  }
}

void CalibrationWizard::set_time(qint64 t_us) { verify_->set_time(t_us); }
void CalibrationWizard::set_frames_offset_us(qint64 us) { verify_->set_frames_offset_us(us); }

void CalibrationWizard::go_to(Step s) {
  // An event camera alone has no RGB frame to verify on: Verify is passed over.
  if (s == kVerify && rig_ && !rig_->has_rgb()) s = pages_->currentIndex() == kExport ? kResults : kExport;
  steps_->setCurrentRow(static_cast<int>(s));
  pages_->setCurrentIndex(static_cast<int>(s));
  if (s == kExport) update_export_note();
  update_nav();
}

void CalibrationWizard::update_export_note() {
  const auto r = rig();
  QString note;
  if (r && format_->currentIndex() == 2) {
    for (const calib::FormatFit& fit : calib::FitRigToFormat(*r, calib::RigFormat::kKalibrCamchain)) {
      if (!fit.refitted) continue;
      const QString cam = QString::fromStdString(fit.camera);
      note += (note.isEmpty() ? "" : "\n") +
              (fit.max_px > calib::kMaxFormatRefitPx
                   ? QString("Kalibr's radtan has no k3: %1's k3 cannot be dropped (the best four-coefficient "
                             "model is up to %2 px off). Recalibrate with \"Fix k3\" for Kalibr, or export JSON or "
                             "OpenCV YAML.")
                         .arg(cam)
                         .arg(fit.max_px, 0, 'f', 2)
                   : QString("Kalibr's radtan has no k3: %1 will be refitted to k1 k2 p1 p2 (%2 px RMS, at most %3 "
                             "px from the calibrated model).")
                         .arg(cam)
                         .arg(fit.rms_px, 0, 'f', 3)
                         .arg(fit.max_px, 0, 'f', 3));
    }
  }
  export_note_->setText(note);
  export_note_->setVisible(!note.isEmpty());
}

CalibrationWizard::Step CalibrationWizard::step() const {
  return static_cast<Step>(pages_->currentIndex());
}

void CalibrationWizard::update_nav() {
  back_->setEnabled(step() > 0);
  next_->setEnabled(step() < kStepCount - 1);
}

void CalibrationWizard::say(const QString& m, bool error) {
  message_ = m;
  message_label_->setText(m);
  message_label_->setStyleSheet(error ? "color: #e05050;" : "");
  emit status(m);
}

Result<calib::CheckerboardOptions> CalibrationWizard::board() const {
  calib::CheckerboardOptions b;
  b.inner_cols = inner_cols_->value();
  b.inner_rows = inner_rows_->value();
  b.square_m = square_m_->value();
  SACCADE_RETURN_IF_ERROR(b.Check());
  return b;
}

calib::BlinkOptions CalibrationWizard::blink() const {
  calib::BlinkOptions o;
  o.period_us = blink_us_->value();
  o.rgb_time_offset_us = offset_us_->value();
  return o;
}

calib::MonoOptions CalibrationWizard::mono_options() const {
  calib::MonoOptions o;
  o.model = model_->currentIndex() == 1 ? DistortionModel::kEquidistant : DistortionModel::kRadTan;
  o.fix_k3 = fix_k3_->isChecked();
  o.fix_aspect = fix_aspect_->isChecked();
  o.zero_tangential = zero_tangential_->isChecked();
  o.weight_views = weight_views_->isChecked();
  return o;
}

Status CalibrationWizard::load_rig(const QString& path) {
  auto r = calib::ReadRigFile(path.toStdString());
  if (!r.ok()) return r.status();
  rig_ = *r;
  verify_->set_rig(*r, 1.0,
                   "Rig read from " + QFileInfo(path).fileName() +
                       ": its transfer error is measured when it is calibrated here.");
  say("Read the rig of " + path + ": verify it on the open sequence, export or attach it");
  go_to(kVerify);
  return Status::Ok();
}

void CalibrationWizard::extract() {
  auto b = board();
  if (!b.ok()) return say("Board: " + QString::fromStdString(b.status().message()), true);
  if (events_path_->text().isEmpty())
    return say(
        "Give the event recording in step 2, and the RGB frames for an event + RGB rig (or open a "
        "calibration session first)",
        true);
  ExtractRequest r;
  r.events = events_path_->text().toStdString();
  r.frames = frames_path_->text().toStdString();
  r.board = *b;
  r.blink = blink();
  r.detector = detector_->currentIndex() == 1   ? calib::Detector::kSectorBased
               : detector_->currentIndex() == 2 ? calib::Detector::kClassic
                                                : calib::Detector::kAuto;
  r.sequence = seq_;
  r.rgb_exposure_us = rgb_exposure_us_;
  if (seq_ && seq_->session && seq_->session->gt.count("poses") &&
      seq_->session->gt.count("corners")) {
    r.true_poses = seq_->session->resolve(seq_->session->gt.at("poses"));
    r.true_corners = seq_->session->resolve(seq_->session->gt.at("corners"));
  }
  gallery_->set_entries({});
  progress_->setValue(0);
  progress_->show();
  cancel_->show();
  emit busy(true);
  say("Finding the still poses and their corners...");
  go_to(kPoses);
  job_->extract(std::move(r));
}

void CalibrationWizard::fill_gallery() {
  std::vector<widgets::CornerGallery::Entry> entries;
  const ExtractedPoses& x = job_->poses();
  for (size_t i = 0; i < x.poses.size(); ++i) {
    const auto& p = x.poses[i];
    widgets::CornerGallery::Entry e;
    e.name = QString::fromStdString(p.event.name);
    e.event = ToQImage(x.event_views[i]).copy();
    e.rgb = ToQImage(x.rgb_views[i]).copy();
    if (x.event_only) {
      e.usable = p.event.found;
      e.status = e.usable ? QString("event camera (%1)").arg(QString::fromStdString(p.event.detector))
                          : QString("event camera: no board");
      entries.push_back(e);
      continue;
    }
    e.usable = p.event.found && p.rgb.found;
    e.status = e.usable ? QString("both cameras (%1 / %2)")
                              .arg(QString::fromStdString(p.event.detector),
                                   QString::fromStdString(p.rgb.detector))
               : !p.event.found && !p.rgb.found ? "no board in either camera"
               : !p.event.found                 ? "event camera: no board"
               : p.rgb_frame < 0                ? "RGB: no still frame with the board"
                                                : "RGB: no board";
    entries.push_back(e);
  }
  gallery_->set_entries(entries);
}

void CalibrationWizard::on_extracted(bool ok, const QString& m) {
  progress_->hide();
  cancel_->hide();
  emit busy(false);
  if (!ok) return say("Finding the poses failed: " + m, true);
  fill_gallery();
  const auto n = gallery_->included_poses().size();
  const auto& found = job_->poses();
  if (found.time_offset) {
    const auto& t = *found.time_offset;
    measured_offset_->setText(QString("measured from the blink: <b>%1 &plusmn; %2 &micro;s</b>")
                                  .arg(t.offset_us)
                                  .arg(t.std_us, 0, 'f', 0));
    measured_offset_->setToolTip(QString::fromStdString(
        "t_event = t_rgb + offset, from " + std::to_string(t.frames) + " RGB frames against the " +
        std::to_string(t.period_us) + " us blink; written into the exported rig" +
        (t.note.empty() ? std::string() : ". " + t.note)));
    use_offset_->setVisible(std::llabs(t.offset_us - offset_us_->value()) > 1000);
  } else {
    measured_offset_->setText("offset not measured");
    measured_offset_->setToolTip(QString::fromStdString(found.time_offset_why));
    use_offset_->hide();
  }
  measured_offset_->show();
  say(QString("%1; %2 with the board in %3. Check them, then calibrate.")
          .arg(m)
          .arg(n)
          .arg(found.event_only ? "the event camera (no RGB frames: the event camera alone)" : "both cameras"),
      n < 3);
}

void CalibrationWizard::calibrate() {
  if (!job_->has_poses()) return say("Find the poses first (step 2)", true);
  auto b = board();
  if (!b.ok()) return say("Board: " + QString::fromStdString(b.status().message()), true);
  const auto idx = gallery_->included_poses();
  if (idx.size() < 3)
    return say(QString("%1 poses checked: at least 3 are needed (10 or more for a good rig)")
                   .arg(idx.size()),
               true);
  progress_->setValue(0);
  progress_->show();
  cancel_->show();
  emit busy(true);
  say(QString("Calibrating with %1 poses...").arg(idx.size()));
  go_to(kCalibrate);
  job_->calibrate(idx, *b, mono_options());
}

void CalibrationWizard::exclude_and_recalibrate(const std::vector<int>& poses) {
  for (int p : poses) gallery_->set_included(p, false);
  calibrate();
}

void CalibrationWizard::on_calibrated(bool ok, const QString& m) {
  progress_->hide();
  cancel_->hide();
  emit busy(false);
  if (!ok) {
    log_->appendPlainText("Failed: " + m);
    return say("The calibration failed: " + m, true);
  }
  const CalibrationOutcome& o = job_->outcome();
  if (o.event_only) {  // an event camera alone: no RGB camera to verify on
    Rig alone;
    alone.event_camera = o.event_only->camera;
    rig_ = alone;
    results_->set_outcome(o, job_->poses(), *board());
    log_->appendPlainText(QString("%1: RMS %2 px, mean %3 px")
                              .arg(m)
                              .arg(o.event_only->rms_px, 0, 'f', 3)
                              .arg(o.event_only->mean_px, 0, 'f', 3));
    say(QString("%1: RMS %2 px. Export the camera in step 7 (no RGB camera to verify on).")
            .arg(m)
            .arg(o.event_only->rms_px, 0, 'f', 3));
    go_to(kResults);
    return;
  }
  rig_ = o.result.rig();
  if (job_->has_poses() && job_->poses().time_offset) rig_->rgb_time_offset_us = job_->poses().time_offset->offset_us;
  results_->set_outcome(o, job_->poses(), *board());
  verify_->set_outcome(*rig(), o);
  const auto& s = o.result.stereo;
  log_->appendPlainText(
      QString("%1: event RMS %2 px, RGB RMS %3 px, stereo RMS %4 px, transfer %5 px%6")
          .arg(m)
          .arg(s.first.rms_px, 0, 'f', 3)
          .arg(s.second.rms_px, 0, 'f', 3)
          .arg(s.rms_px, 0, 'f', 3)
          .arg(o.result.transfer_error_px, 0, 'f', 3)
          .arg(s.joint_refined ? " (joint refinement)" : ""));
  say(QString("%1: stereo RMS %2 px, transfer error %3 px at the pattern's depth")
          .arg(m)
          .arg(s.rms_px, 0, 'f', 3)
          .arg(o.result.transfer_error_px, 0, 'f', 3));
  go_to(kResults);
}

Status CalibrationWizard::export_rig(const QString& path) {
  const auto r = rig();
  if (!r) return Status::InvalidArgument("no rig yet: calibrate first");
  if (path.isEmpty()) return Status::InvalidArgument("choose a file to export the rig to");
  std::vector<std::string> notes;
  SACCADE_RETURN_IF_ERROR(calib::WriteRigFile(path.toStdString(), *r, &notes));
  exported_ = path;
  {  // The form shows what was written.
    const QSignalBlocker block(format_);
    const auto f = calib::RigFormatOf(path.toStdString());
    format_->setCurrentIndex(!f.ok() || *f == calib::RigFormat::kSaccadeJson ? 0
                             : *f == calib::RigFormat::kOpenCvYaml           ? 1
                                                                             : 2);
    export_path_->setText(path);
  }
  QFile f(path);
  if (f.open(QIODevice::ReadOnly)) export_preview_->setPlainText(QString::fromUtf8(f.readAll()));
  QString wrote = "Wrote " + path;
  for (const auto& n : notes) wrote += "; " + QString::fromStdString(n);
  say(wrote);
  update_export_note();
  return Status::Ok();
}

void CalibrationWizard::attach_to_session() {
  const auto r = rig();
  if (!r) return say("No rig yet: calibrate first", true);
  if (!seq_ || !seq_->session)
    return say("The open sequence has no session file to attach the rig to", true);
  QString path = exported_;
  if (path.isEmpty() || !path.endsWith(".json", Qt::CaseInsensitive)) {
    // Sessions name Saccade rig files: write one beside the session.
    path = QString::fromStdString(seq_->session->folder) + "/rig_calibrated.json";
    const Status st = WriteRigJson(path.toStdString(), *r);
    if (!st.ok()) return say(QString::fromStdString(st.message()), true);
  }
  emit attach_requested(path);
}

}  // namespace saccade::app
