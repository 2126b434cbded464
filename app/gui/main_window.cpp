#include "app/gui/main_window.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QDockWidget>
#include <QComboBox>
#include <QScrollArea>
#include <QLabel>
#include <QMenuBar>
#include <QCloseEvent>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QInputDialog>
#include <QFileInfo>
#include <QDir>
#include <QMimeData>
#include <QMessageBox>
#include <QProgressBar>
#include <QSplitter>
#include <QStackedWidget>
#include <QStatusBar>
#include <QToolButton>

#include "app/gui/annotation_controller.h"
#include "app/gui/annotation_panel.h"
#include "app/gui/annotation_tool.h"
#include "app/gui/cache_dialog.h"
#include "engine/io/native_cache.h"
#include "app/gui/calibration_wizard.h"
#include "app/gui/demo_controller.h"
#include "app/gui/detection_panel.h"
#include "app/gui/recent_files.h"
#include "app/gui/dock_fit.h"
#include "app/gui/sequence_job.h"
#include "app/gui/text_import_dialog.h"
#include "app/gui/sequence_views.h"
#include "app/gui/form_state.h"
#include "app/gui/roi_tool.h"
#include "app/gui/session_controller.h"
#include "app/gui/view_menu.h"
#include "app/gui/source_watcher.h"
#include "app/gui/timeline_controller.h"
#include "app/gui/timeline_panel.h"
#include "app/gui/ttc_panel.h"
#include "widgets/timeline_widget.h"
#include <QTimer>
#include <QVBoxLayout>
#include "engine/session/sequence.h"
#include "engine/session/session_file.h"
#include "widgets/image_view.h"
#include "widgets/plot_export.h"
#include "widgets/plot_panel.h"
#include "engine/repr/event_frame.h"

#include <set>

#include "engine/core/log.h"
#include "engine/core/version.h"
#include "engine/live/net.h"
#include "app/gui/live_controller.h"
#include "widgets/log_view.h"
#include "widgets/message_panel.h"
#include "widgets/space_time_view.h"

namespace saccade::app {

namespace {
const char* kNoSequence = "No sequence loaded";
}

MainWindow::~MainWindow() = default;

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Saccade");
  setObjectName("MainWindow");
  setAcceptDrops(true);
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks | QMainWindow::AllowNestedDocks);
  session_ = new SessionController(this);
  build_central();
  build_docks();
  views_ = std::make_unique<SequenceViews>(event_view_, frame_view_, space_time_);
  views_->set_depth_view(depth_view_);
  // One time base for the captions, the timeline, the plots and the status line.
  // (A load sets the origin before it shows the first window; the toggle redraws, below.)
  connect(timeline_, &TimelineController::time_origin_changed, this, [this](qint64 origin) {
    views_->set_time_origin(origin);
    plots_->set_time_origin(origin);
  });
  demo_ = new DemoController(this, event_view_, frame_view_);
  build_menus();
  build_live();
  mode_label_ = new QLabel(this);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setMaximumWidth(260);
  progress_->setFormat("%p%");
  progress_->hide();
  cancel_ = new QToolButton(this);
  cancel_->setText("Cancel");
  cancel_->hide();
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(cancel_);
  statusBar()->addPermanentWidget(mode_label_);
  job_ = new SequenceJob(this);
  connect(cancel_, &QToolButton::clicked, this, [this] { job_->cancel(); });
  connect(job_, &SequenceJob::progress, this, [this](double f, const QString& stage) {
    // Each repaint composites the whole window (its views are OpenGL widgets), which
    // costs a core in software GL: repaint only what changed.
    const int value = static_cast<int>(f * 1000);
    if (value != progress_->value()) progress_->setValue(value);
    if (stage != statusBar()->currentMessage()) statusBar()->showMessage(stage);
  });
  connect(job_, &SequenceJob::loaded, this, &MainWindow::on_loaded);
  watcher_ = new SourceWatcher(this);
  connect(watcher_, &SourceWatcher::source_changed, this, [this](const QString& path) {
    statusBar()->showMessage(path + " changed on disk since it was opened: File > Reload (F5) shows the new version");
    LogWarn("{} changed on disk since it was opened; File > Reload (F5) shows the new version", path.toStdString());
    if (reload_action_) reload_action_->setEnabled(true);
  });
  cloud_timer_ = new QTimer(this);
  cloud_timer_->setSingleShot(true);
  cloud_timer_->setInterval(60);
  // The 3-D cloud is rebuilt only while its view is shown (and when it is shown again).
  connect(cloud_timer_, &QTimer::timeout, this, [this] {
    if (space_time_->isVisible()) views_->show_cloud(timeline_->time());
  });
  connect(docks_["SpaceTimeDock"], &QDockWidget::visibilityChanged, this, [this](bool on) {
    if (on) views_->show_cloud(timeline_->time());
  });
  connect(timeline_, &TimelineController::visible_changed, plots_, &widgets::PlotPanel::set_visible);
  connect(plots_, &widgets::PlotPanel::seek_requested, timeline_, &TimelineController::seek);
  connect(timeline_, &TimelineController::in_out_changed, ttc_panel_, &TtcPanel::set_range);
  connect(ttc_panel_, &TtcPanel::overlay_changed, this,
          [this](const std::optional<TtcOverlay>& o) { views_->set_ttc_overlay(o); });
  connect(ttc_panel_, &TtcPanel::status, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  connect(timeline_, &TimelineController::in_out_changed, detection_panel_, &DetectionPanel::set_range);
  connect(detection_panel_, &DetectionPanel::overlay_changed, this,
          [this](const std::optional<DetectionOverlay>& o) { views_->set_detection_overlay(o); });
  connect(detection_panel_, &DetectionPanel::status, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  build_annotation();
  connect(calibration_, &CalibrationWizard::status, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  connect(calibration_, &CalibrationWizard::attach_requested, this, [this](const QString& rig) {
    const Status st = session_->attach_rig(rig);
    if (!st.ok()) {
      statusBar()->showMessage(QString::fromStdString(st.message()), 8000);
      if (interactive_) QMessageBox::warning(this, "Attach the rig", QString::fromStdString(st.message()));
      return;
    }
    statusBar()->showMessage("The session now uses " + rig, 8000);
    reload();
  });
  connect(timeline_, &TimelineController::time_changed, this, [this](qint64 t) {
    views_->show(t);
    annotations_->set_time(t);
    plots_->set_cursor(t);
    ttc_panel_->set_time(t);
    detection_panel_->set_time(t);
    calibration_->set_time(t);
    if (!cloud_timer_->isActive()) cloud_timer_->start();
  });
  connect(job_, &SequenceJob::failed, this, &MainWindow::on_failed);
  roi_tool_ = new RoiTool(event_view_, views_.get(), [this] { return mode() != Mode::kAnnotate; }, this);
  connect(roi_tool_, &RoiTool::changed, session_, &SessionController::mark_modified);
  // The pixel under the mouse: its events in the window (jAER's and Metavision's read-out).
  connect(event_view_, &widgets::ImageView::mouse_moved, this, [this](QPointF p, Qt::MouseButtons buttons) {
    if (buttons == Qt::NoButton)
      if (const QString r = views_->event_readout(p); !r.isEmpty()) statusBar()->showMessage(r, 4000);
  });
  // What a session keeps: settings mark it modified, looking around only moved.
  connect(timeline_, &TimelineController::in_out_changed, session_, &SessionController::mark_modified);
  connect(timeline_, &TimelineController::visible_changed, session_, &SessionController::mark_view_moved);
  connect(timeline_, &TimelineController::time_changed, session_, &SessionController::mark_view_moved);
  for (QWidget* form : {static_cast<QWidget*>(ttc_panel_), static_cast<QWidget*>(detection_panel_)})
    WatchForm(form, session_, [this] { session_->mark_modified(); });
  connect(session_, &SessionController::reload_requested, this, &MainWindow::reload);
  connect(session_, &SessionController::status, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  connect(session_, &SessionController::saved, this, [this](const QString& path) {
    watcher_->accept(path);
    if (path == current_path_) return;
    current_path_ = path;  // after "Save session as", Reload opens the new session
    recent_->add(path);
    setWindowTitle("Saccade - " + path);
  });
  statusBar()->showMessage(kNoSequence);
  set_mode(Mode::kInspect);
  LogInfo("Saccade {} started", kVersion);
}

void MainWindow::build_central() {
  event_panel_ = new widgets::MessagePanel(
      QString("Events: %1").arg(kNoSequence),
      "The event view shows the window of events ending at the playhead.", this);
  frame_panel_ = new widgets::MessagePanel(
      QString("RGB: %1").arg(kNoSequence),
      "The RGB view shows the frame nearest to the playhead, with the same overlays.", this);
  event_panel_->setObjectName("EventView");
  frame_panel_->setObjectName("FrameView");
  event_view_ = new widgets::ImageView(this);
  frame_view_ = new widgets::ImageView(this);
  event_view_->setObjectName("EventImage");
  frame_view_->setObjectName("FrameImage");
  event_stack_ = new QStackedWidget(this);
  event_stack_->addWidget(event_panel_);
  event_stack_->addWidget(event_view_);
  frame_stack_ = new QStackedWidget(this);
  frame_stack_->addWidget(frame_panel_);
  frame_stack_->addWidget(frame_view_);
  auto* split = new QSplitter(Qt::Horizontal, this);
  split->addWidget(event_stack_);
  split->addWidget(frame_stack_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 1);
  calibration_ = new CalibrationWizard(this);
  // Scrolled, so that the wizard's pages do not set the window's minimum size.
  auto* calibration_scroll = new QScrollArea(this);
  calibration_scroll->setWidgetResizable(true);
  calibration_scroll->setFrameShape(QFrame::NoFrame);
  calibration_scroll->setWidget(calibration_);
  central_stack_ = new QStackedWidget(this);
  central_stack_->addWidget(split);
  central_stack_->addWidget(calibration_scroll);
  setCentralWidget(central_stack_);
}

QDockWidget* MainWindow::add_dock(const QString& name, const QString& title, QWidget* content,
                                  Qt::DockWidgetArea area) {
  auto* d = new QDockWidget(title, this);
  d->setObjectName(name);
  d->setWidget(content);
  addDockWidget(area, d, Qt::Vertical);
  docks_[name] = d;
  return d;
}

void MainWindow::build_docks() {
  timeline_ = new TimelineController(this);
  timeline_panel_ = new TimelinePanel(timeline_, this, this);
  add_dock("TimelineDock", "Timeline", timeline_panel_, Qt::BottomDockWidgetArea);
  plots_ = new widgets::PlotPanel(this);
  plots_stack_ = new QStackedWidget(this);
  plots_stack_->addWidget(new widgets::MessagePanel(
      "No plots yet", "Time series of the sequence and its pipelines (TTC, IWE contrast, detections) appear here.", this));
  plots_stack_->addWidget(plots_);
  add_dock("PlotsDock", "Plots", plots_stack_, Qt::BottomDockWidgetArea);
  space_time_ = new widgets::SpaceTimeView(this);
  add_dock("SpaceTimeDock", "Space-time (x, y, t)", space_time_, Qt::RightDockWidgetArea);
  depth_view_ = new widgets::ImageView(this);
  depth_view_->setObjectName("DepthImage");
  add_dock("DepthDock", "Depth", depth_view_, Qt::RightDockWidgetArea)->hide();  // shown for sequences with depth
  tabifyDockWidget(docks_["SpaceTimeDock"], docks_["DepthDock"]);
  ttc_panel_ = new TtcPanel(plots_, this);
  detection_panel_ = new DetectionPanel(plots_, this);
  auto* forms = new QWidget(this);
  auto* forms_layout = new QVBoxLayout(forms);
  forms_layout->setContentsMargins(0, 0, 0, 0);
  forms_layout->addWidget(ttc_panel_);
  forms_layout->addWidget(detection_panel_);
  // Scrolled, so that the pipeline forms never set the window's minimum height.
  auto* pipelines = new QScrollArea(this);
  pipelines->setWidget(forms);
  pipelines->setWidgetResizable(true);
  pipelines->setFrameShape(QFrame::NoFrame);
  pipelines->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  FitScrollToForm(pipelines);
  add_dock("PipelinesDock", "Pipelines", pipelines, Qt::LeftDockWidgetArea);
  log_view_ = new widgets::LogView(this);
  add_dock("LogDock", "Log", log_view_, Qt::BottomDockWidgetArea);
  tabifyDockWidget(docks_["PlotsDock"], docks_["LogDock"]);
  docks_["PlotsDock"]->raise();
  docks_["SpaceTimeDock"]->raise();
  resizeDocks({docks_["SpaceTimeDock"]}, {380}, Qt::Horizontal);
  resizeDocks({docks_["PipelinesDock"]}, {260}, Qt::Horizontal);
  resizeDocks({docks_["TimelineDock"], docks_["PlotsDock"]}, {110, 220}, Qt::Vertical);
}

void MainWindow::build_menus() {
  QMenu* file = menuBar()->addMenu("&File");
  QAction* open = file->addAction("&Open...", this, &MainWindow::choose_file);
  open->setShortcut(QKeySequence::Open);
  recent_ = new RecentFiles(file->addMenu("Open &Recent"), this);
  connect(recent_, &RecentFiles::open_requested, this, &MainWindow::open_path);
  file->addAction("Open the &demo", this, [this] { open_demo("forward-collision"); });
  reload_action_ = file->addAction("Re&load", this, &MainWindow::reload);
  reload_action_->setShortcut(QKeySequence(Qt::Key_F5));
  reload_action_->setEnabled(false);
  file->addSeparator();
  QMenu* add = file->addMenu("&Add stream");
  for (const auto& [text, role] : {std::pair<const char*, const char*>{"&RGB frames (video or image folder)...", "frames"},
                                   {"&Depth (16-bit image folder)...", "depth"},
                                   {"&IMU log (CSV)...", "imu"},
                                   {"&Odometry log (CSV)...", "odometry"}}) {
    const std::string r = role;
    add->addAction(text, this, [this, r] { session_->add_stream_interactively(r); })->setObjectName(QString("add-") + role);
  }
  QAction* save = file->addAction("&Save session", this, [this] { session_->save_interactively(false); });
  save->setShortcut(QKeySequence("Ctrl+Alt+S"));  // Ctrl+S saves the annotations
  QAction* save_as = file->addAction("Save session &as...", this, [this] { session_->save_interactively(true); });
  save_as->setShortcut(QKeySequence::SaveAs);
  file->addAction("&Export plots (PNG, SVG, CSV)...", this, [this] { widgets::ExportPlotsDialog(*plots_); });
  file->addAction("Export &video (in / out range)...", this, [this] { demo_->export_video_dialog(); });
  file->addSeparator();
  file->addAction("&Cache settings...", this, [this] {
    CacheDialog dialog(QString::fromStdString(io::DefaultCacheDir()), this);
    dialog.exec();
  })->setObjectName("cache-settings");
  file->addSeparator();
  QAction* quit = file->addAction("&Quit", this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* view = menuBar()->addMenu("&View");
  for (const char* name : {"TimelineDock", "PlotsDock", "SpaceTimeDock", "DepthDock", "PipelinesDock", "LogDock"})
    view->addAction(docks_[name]->toggleViewAction());
  view->addSeparator();
  AddRepresentationMenu(view, views_.get(), [this] { session_->mark_modified(); });
  AddEventViewMenus(view, views_.get(), [this] { session_->mark_modified(); });
  AddStreamOffsetActions(view, this, views_.get(), [this](const std::string& role) { stream_offset_changed(role); });
  AddRoiMenu(
      view, this, views_.get(),
      [this](const QRect& r) {
        ttc_panel_->set_fixed_box(r.left(), r.top(), r.left() + r.width(), r.top() + r.height());
        docks_["PipelinesDock"]->show();
        statusBar()->showMessage("The TTC target is now the ROI's box", 6000);
      },
      [this] { session_->mark_modified(); });
  QAction* reset_zoom = view->addAction("Reset &zoom (event and RGB views)", this, [this] {
    event_view_->reset_zoom();
    frame_view_->reset_zoom();
  });
  reset_zoom->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_0));
  Add3dViewMenu(view, views_.get(), [this] { space_time_->reset_camera(); }, [this] { session_->mark_modified(); });
  view->addSeparator();
  QAction* absolute = view->addAction("Sensor's absolute &clock");
  absolute->setObjectName("time-absolute");
  absolute->setCheckable(true);
  absolute->setToolTip("Show times on the sensor's own clock instead of since the recording's start (every view)");
  connect(absolute, &QAction::toggled, this, [this](bool on) {
    timeline_->set_absolute_time(on);
    if (views_->sequence()) views_->show(timeline_->time());  // the captions on the other clock
  });

  QMenu* modes = menuBar()->addMenu("&Mode");
  mode_actions_ = new QActionGroup(this);
  int key = Qt::Key_1;
  for (Mode m : {Mode::kInspect, Mode::kCalibrate, Mode::kAnnotate, Mode::kDemo}) {
    QString label = ModeName(m);
    label[0] = label[0].toUpper();
    QAction* a = modes->addAction(label);
    a->setCheckable(true);
    a->setData(static_cast<int>(m));
    a->setShortcut(QKeySequence(Qt::ALT | key++));  // Ctrl+0..9 relabel in Annotate mode (CVAT)
    mode_actions_->addAction(a);
    connect(a, &QAction::triggered, this, [this, m] { set_mode(m); });
  }

  QMenu* help = menuBar()->addMenu("&Help");
  help->addAction("&About Saccade", this, &MainWindow::show_about);
}

void MainWindow::set_mode(Mode mode) {
  mode_ = mode;
  if (mode == Mode::kDemo) demo_->enter(interactive_);
  else demo_->leave();
  for (QAction* a : mode_actions_->actions()) a->setChecked(a->data().toInt() == static_cast<int>(mode));
  QString label = ModeName(mode);
  label[0] = label[0].toUpper();
  mode_label_->setText("Mode: " + label);
  session_->mark_modified();
  annotation_panel_->set_active(mode == Mode::kAnnotate);
  central_stack_->setCurrentIndex(mode == Mode::kCalibrate ? 1 : 0);
  // The wizard takes the room of the pipelines, plots and 3-D docks; the timeline stays for scrubbing.
  if (mode == Mode::kCalibrate && hidden_for_calibration_.isEmpty()) {
    for (const char* name : {"PipelinesDock", "SpaceTimeDock", "PlotsDock", "LogDock", "AnnotationsDock", "DepthDock"})
      if (QDockWidget* d = docks_.value(name); d && d->isVisible()) {
        d->hide();
        hidden_for_calibration_ << d;
      }
    // Alone at the bottom the timeline would take the plots' height from the wizard.
    QDockWidget* t = docks_["TimelineDock"];
    timeline_height_before_calibration_ = t->height();
    resizeDocks({t}, {t->minimumSizeHint().height() + 10}, Qt::Vertical);
  } else if (mode != Mode::kCalibrate && !hidden_for_calibration_.isEmpty()) {
    for (QDockWidget* d : hidden_for_calibration_) d->show();
    hidden_for_calibration_.clear();
    resizeDocks({docks_["TimelineDock"]}, {timeline_height_before_calibration_}, Qt::Vertical);
  }
  refresh_annotation_views();
  if (mode == Mode::kAnnotate) {
    docks_["AnnotationsDock"]->show();
    docks_["AnnotationsDock"]->raise();
  }
}

void MainWindow::set_autosave(bool on) { session_->set_autosave(on); }

void MainWindow::set_interactive(bool interactive) {
  interactive_ = interactive;
  annotations_->set_interactive(interactive);
  calibration_->set_interactive(interactive);
}

AnnotationTool* MainWindow::annotation_tool(const std::string& camera) const {
  return camera == "rgb" ? rgb_tool_ : event_tool_;
}

void MainWindow::build_annotation() {
  annotations_ = new AnnotationController(this, this);
  event_tool_ = new AnnotationTool(event_view_, "event", annotations_, this);
  rgb_tool_ = new AnnotationTool(frame_view_, "rgb", annotations_, this);
  annotation_panel_ = new AnnotationPanel(annotations_, {event_tool_, rgb_tool_}, this, this);
  // Scrolled, so that the panel's contents (long paths, the objects list) never
  // resize the dock or set the window's minimum size.
  auto* scroll = new QScrollArea(this);
  scroll->setWidget(annotation_panel_);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  FitScrollToForm(scroll);
  add_dock("AnnotationsDock", "Annotations", scroll, Qt::RightDockWidgetArea);
  tabifyDockWidget(docks_["SpaceTimeDock"], docks_["AnnotationsDock"]);
  docks_["SpaceTimeDock"]->raise();
  resizeDocks({docks_["SpaceTimeDock"]}, {380}, Qt::Horizontal);
  QMenu* menu = menuBar()->addMenu("&Annotate");
  for (const char* name : {"draw", "draw-shape", "keyframe", "outside", "next-keyframe", "previous-keyframe", "occluded",
                           "lock", "hide", "delete", "copy", "paste", "propagate", "undo", "redo", "save", "shortcuts"})
    menu->addAction(annotation_panel_->action(name));
  menu->addSeparator();
  menu->addAction("&Export annotations...", this, &MainWindow::export_annotations);
  menu->addAction("&Import annotations...", this, &MainWindow::import_annotations);
  connect(annotations_, &AnnotationController::changed, this, &MainWindow::refresh_annotation_views);
  connect(annotations_, &AnnotationController::time_changed, this, [this] {
    views_->set_annotation_boxes(event_tool_->decorate(annotations_->boxes_for("event")),
                                 rgb_tool_->decorate(annotations_->boxes_for("rgb")));
  });
  for (AnnotationTool* t : {event_tool_, rgb_tool_})
    connect(t, &AnnotationTool::preview_changed, this, &MainWindow::refresh_annotation_views);
  connect(annotations_, &AnnotationController::status, this, [this](const QString& m) { statusBar()->showMessage(m, 8000); });
  connect(annotation_panel_, &AnnotationPanel::export_requested, this, &MainWindow::export_annotations);
  connect(annotation_panel_, &AnnotationPanel::import_requested, this, &MainWindow::import_annotations);
  annotation_panel_->set_seek([this](qint64 t) { timeline_->seek(t); });
  annotation_panel_->set_detection_source([this] {
    return views_->detection_overlay() ? views_->detection_overlay()->boxes : std::vector<QRectF>();
  });
  timeline_panel_->set_arrow_hook([this](int dx, bool shift) { return annotation_panel_->arrow(dx, 0, shift); });
}

void MainWindow::refresh_annotation_views() {
  if (!annotations_->has_sequence()) return;
  views_->set_annotation_boxes(event_tool_->decorate(annotations_->boxes_for("event")),
                               rgb_tool_->decorate(annotations_->boxes_for("rgb")));
  double fraction = 0;
  auto cover = annotations_->coverage("event", &fraction);
  auto* tl = timeline_panel_->timeline();
  // The bar shows once there is something to show, or while annotating.
  const bool show = !annotations_->annotations().objects.empty() || mode_ == Mode::kAnnotate;
  tl->set_coverage(show ? std::move(cover) : decltype(cover)(), show ? QString("annotated %1 %").arg(fraction * 100, 0, 'f', 0) : QString());
  tl->set_keyframes(annotations_->selected_keyframes());
}

void MainWindow::export_annotations() {
  struct Choice {
    const char* filter;
    annot::Format format;
    bool folder;
  };
  static const Choice choices[] = {{"Saccade annotations (*.json)", annot::Format::kSaccade, false},
                                   {"COCO 1.0 detection (*.json)", annot::Format::kCoco, false},
                                   {"CVAT for video 1.1 (*.xml)", annot::Format::kCvatVideo, false},
                                   {"YOLO 1.1 folder (*)", annot::Format::kYolo, true},
                                   {"MOTChallenge folder (*)", annot::Format::kMot, true},
                                   {"Event boxes (*.npy)", annot::Format::kNpy, false},
                                   {"Boxes CSV (*.csv)", annot::Format::kBoxesCsv, false}};
  QStringList filters;
  for (const auto& c : choices) filters << c.filter;
  QString chosen;
  const QString path = QFileDialog::getSaveFileName(this, "Export annotations", QString(), filters.join(";;"), &chosen);
  if (path.isEmpty()) return;
  const Choice* c = &choices[std::max(0, static_cast<int>(filters.indexOf(chosen)))];
  QString camera;
  std::set<std::string> cams;
  for (const auto& o : annotations_->annotations().objects) cams.insert(o.camera);
  if (cams.size() > 1 && c->format != annot::Format::kSaccade && c->format != annot::Format::kBoxesCsv) {
    bool ok = false;
    camera = QInputDialog::getItem(this, "Export annotations", "This format holds one camera:", {"event", "rgb"}, 0,
                                   false, &ok);
    if (!ok) return;
  }
  const Status st = annotations_->export_to(path, c->format, camera);
  if (!st.ok()) QMessageBox::warning(this, "Export annotations", QString::fromStdString(st.message()));
}

void MainWindow::import_annotations() {
  const QString path = QFileDialog::getOpenFileName(
      this, "Import annotations", QString(),
      "Annotations (*.json *.xml *.npy *.csv *.txt);;YOLO or MOT folder: pick obj.names or gt/gt.txt (*.names *.txt);;All files (*)");
  if (path.isEmpty()) return;
  // A YOLO or MOT folder is picked through its obj.names or gt/gt.txt.
  QString target = path;
  const QFileInfo fi(path);
  if (fi.fileName() == "obj.names") target = fi.dir().path();
  else if (fi.fileName() == "gt.txt" && fi.dir().dirName() == "gt") target = QFileInfo(fi.dir().path()).dir().path();
  const Status st = annotations_->import_from(target);
  if (!st.ok()) QMessageBox::warning(this, "Import annotations", QString::fromStdString(st.message()));
}

QDockWidget* MainWindow::dock(const QString& name) const { return docks_.value(name, nullptr); }

void MainWindow::open_path(const QString& path) {
  if (live::IsStreamUrl(path.toStdString()) || std::exchange(follow_next_, false)) {
    open_live(path);
    return;
  }
  // A session that reaches outside its folder opens only with the user's consent.
  bool allow_outside = allow_outside_paths_;
  if (!allow_outside && IsSessionFile(path.toStdString())) {
    auto s = ReadSessionFile(path.toStdString(), /*allow_outside_paths=*/true);
    if (s.ok() && !s->outside_entries().empty() && OutsideEntriesTrusted(*s)) {
      allow_outside = true;  // this workstation wrote them so
    } else if (s.ok() && !s->outside_entries().empty()) {
      QStringList entries;
      for (const auto& e : s->outside_entries()) entries << QString::fromStdString(e);
      const auto answer =
          !interactive_ ? QMessageBox::Cancel
                        : QMessageBox::warning(this, "Files outside the session's folder",
                                               "This session refers to files outside its folder " +
                                                   QString::fromStdString(s->folder) + ":\n\n" + entries.join("\n") +
                                                   "\n\nOpen them only if you trust where the session came from.",
                                               QMessageBox::Open | QMessageBox::Cancel, QMessageBox::Cancel);
      if (answer != QMessageBox::Open) {
        LogError("{}: not opened: it refers to files outside its folder ({}); --allow-outside-paths opens it",
                 path.toStdString(), entries.join("; ").toStdString());
        statusBar()->showMessage("Not opened (files outside the session's folder): " + path);
        emit ready(false);
        return;
      }
      allow_outside = true;
    }
  }
  // A text file whose columns its values do not settle: the import dialog.
  const std::optional<io::ReadOptions> read = ReadOptionsToOpen(path, interactive_, this);
  if (!read) {
    statusBar()->showMessage("Not opened: " + path);
    emit ready(false);
    return;
  }
  progress_->setValue(0);
  progress_->show();
  cancel_->show();
  statusBar()->showMessage("Opening " + path);
  recent_->add(path);
  LogInfo("opening {}", path.toStdString());
  current_allowed_outside_ = allow_outside;
  job_->start(path, QString(), allow_outside, *read);
  RememberReadOptions(path, *read);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
  if (e->mimeData()->hasUrls()) e->acceptProposedAction();
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (interactive_ && annotations_->document().modified()) {
    const auto answer = QMessageBox::question(this, "Unsaved annotations",
                                              "Save the annotations (" + annotations_->path() + ") before closing?",
                                              QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel,
                                              QMessageBox::Save);
    if (answer == QMessageBox::Cancel || (answer == QMessageBox::Save && !annotations_->save().ok())) {
      e->ignore();
      return;
    }
    if (answer == QMessageBox::Discard) annotations_->discard_changes();
  }
  if (!session_->confirm_close(interactive_)) {
    e->ignore();
    return;
  }
  e->accept();
}

void MainWindow::dropEvent(QDropEvent* e) {
  const QList<QUrl> urls = e->mimeData()->urls();
  if (!urls.isEmpty() && urls.front().isLocalFile()) open_path(urls.front().toLocalFile());
}

void MainWindow::open_demo(const QString& scenario) {
  progress_->setValue(0);
  progress_->show();
  cancel_->show();
  statusBar()->showMessage("Preparing the " + scenario + " demo");
  job_->start(QString(), scenario);
}

void MainWindow::reload() {
  if (current_path_.isEmpty() || job_->running()) return;
  // The user already agreed to this session's outside entries when it was opened.
  const bool allowed = allow_outside_paths_;
  allow_outside_paths_ = allowed || current_allowed_outside_;
  open_path(current_path_);
  allow_outside_paths_ = allowed;
}

bool MainWindow::loading() const { return job_->running(); }

void MainWindow::choose_file() {
  const QString path = QFileDialog::getOpenFileName(
      this, "Open a recording or session", QString(),
      "Sessions and recordings (*.saccade *.raw *.dat *.aedat4 *.h5 *.hdf5 *.csv *.txt *.npy *.sxc);;All files (*)");
  if (!path.isEmpty() && !offer_follow(path)) open_path(path);
}

void MainWindow::on_loaded(std::shared_ptr<Sequence> seq) {
  if (live_->active() && seq != live_->sequence()) live_->stop();  // another sequence replaces the live one
  session_->leave();  // before the views change for the new sequence
  progress_->hide();
  cancel_->hide();
  views_->set_sequence(seq);
  const auto& info = seq->events->info;
  const int64_t t = start_time_us_ >= 0 ? start_time_us_
                                        : info.t_first_us + static_cast<int64_t>(0.6 * (info.t_last_us - info.t_first_us));
  timeline_panel_->timeline()->set_events(&seq->events->events);
  plots_->clear();
  for (auto& plot : SequencePlots(*seq, views_->stream_offsets())) plots_->add_plot(plot.first, std::move(plot.second));
  ttc_panel_->set_sequence(seq);
  detection_panel_->set_sequence(seq);
  annotations_->set_sequence(seq);
  calibration_->set_sequence(seq);
  plots_stack_->setCurrentIndex(plots_->plot_count() > 0 ? 1 : 0);
  timeline_->set_range(info.t_first_us, info.t_last_us);
  timeline_->seek(t);
  // The session's saved view (playhead, ranges, mode, forms, layout); --at wins.
  if (session_->set_sequence(seq) && start_time_us_ >= 0) timeline_->seek(start_time_us_);
  docks_["DepthDock"]->setVisible(seq->depth != nullptr);  // after the saved layout: it follows the data
  frames_shift_changed();
  views_->show(timeline_->time());
  views_->show_cloud(timeline_->time());
  event_stack_->setCurrentWidget(event_view_);
  frame_stack_->setCurrentWidget(seq->frames ? static_cast<QWidget*>(frame_view_) : frame_panel_);
  if (!seq->frames) frame_panel_->set_message("RGB: no frames", "This sequence has no RGB stream.");
  // Without RGB frames the event view takes the whole central area (back when frames are added).
  frame_stack_->setVisible(seq->frames != nullptr);
  statusBar()->showMessage(views_->summary());
  setWindowTitle("Saccade - " + QString::fromStdString(seq->path));
  current_path_ = QString::fromStdString(seq->path);
  // Noticed if another program changes them while they are shown.
  QStringList files{current_path_, QString::fromStdString(info.path)};
  if (seq->session) {
    files << QString::fromStdString(seq->session->source("events"))
          << QString::fromStdString(seq->session->resolve(seq->session->rig));
    for (const auto& [kind, p] : seq->session->gt) files << QString::fromStdString(seq->session->resolve(p));
    for (const char* log : {"imu", "odometry"})
      if (const std::string p = seq->session->source(log); !p.empty()) files << QString::fromStdString(p);
  }
  // A live file grows on purpose: the live source reports a replaced or cut file itself.
  watcher_->watch(seq->events->events.is_live() ? QStringList() : files);
  reload_action_->setEnabled(true);
  LogInfo("{}", views_->summary().toStdString());
  emit ready(true);
}

void MainWindow::stream_offset_changed(const std::string& role) {
  if (role == "frames") frames_shift_changed();
  if (role == "imu" || role == "odometry") refresh_sensor_plots();
  session_->mark_modified();
}

void MainWindow::refresh_sensor_plots() {
  // The IMU and odometry series again, shifted by their offsets (same names: replaced in place).
  if (!views_->sequence()) return;
  for (auto& [title, series] : SensorPlots(*views_->sequence(), views_->stream_offsets()))
    if (const int p = plots_->find_plot(title); p >= 0)
      for (auto& s : series) plots_->set_series(p, std::move(s));
}

void MainWindow::frames_shift_changed() {
  // Everything that reads RGB frames places them as the views do.
  const int64_t shift = views_->frame_shift_us();
  annotations_->set_frame_shift_us(shift);
  ttc_panel_->set_frames_shift_us(shift);
  detection_panel_->set_frames_shift_us(shift);
  calibration_->set_frames_offset_us(views_->frames_offset_us());  // it verifies rigs of its own
  // The RGB frame ticks on the timeline, at their shifted times.
  const auto& seq = views_->sequence();
  std::vector<qint64> marks;
  if (seq && seq->frames)
    for (int64_t t : seq->frames->timestamps()) marks.push_back(t + shift);
  timeline_panel_->timeline()->set_markers(std::move(marks));
}

void MainWindow::on_failed(const QString& message) {
  progress_->hide();
  cancel_->hide();
  statusBar()->showMessage("Could not open: " + message);
  LogError("{}", message.toStdString());
  event_panel_->set_message("Could not open the sequence", message);
  event_stack_->setCurrentWidget(event_panel_);
  emit ready(false);
}

void MainWindow::show_about() {
  QMessageBox::about(this, "About Saccade",
                     QString("<b>Saccade %1</b><p>Analysis workstation for event cameras paired with RGB "
                             "cameras: timeline scrubbing, calibration, annotation, time-to-collision and "
                             "detection on one timeline.</p>")
                         .arg(kVersion));
}

}  // namespace saccade::app
