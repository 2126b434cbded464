#include "app/gui/main_window.h"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QDockWidget>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QSplitter>
#include <QStatusBar>

#include "engine/core/log.h"
#include "engine/core/version.h"
#include "widgets/log_view.h"
#include "widgets/message_panel.h"
#include "widgets/space_time_view.h"

namespace saccade::app {

namespace {
const char* kNoSequence = "No sequence loaded";
}

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Saccade");
  setObjectName("MainWindow");
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks | QMainWindow::AllowNestedDocks);
  build_central();
  build_docks();
  build_menus();
  mode_label_ = new QLabel(this);
  statusBar()->addPermanentWidget(mode_label_);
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
  auto* split = new QSplitter(Qt::Horizontal, this);
  split->addWidget(event_panel_);
  split->addWidget(frame_panel_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 1);
  setCentralWidget(split);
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
  add_dock("TimelineDock", "Timeline",
           new widgets::MessagePanel(kNoSequence, "Open a recording to see its event rate over time.", this),
           Qt::BottomDockWidgetArea);
  add_dock("PlotsDock", "Plots",
           new widgets::MessagePanel(kNoSequence, "Time series of the sequence and its pipelines appear here.", this),
           Qt::BottomDockWidgetArea);
  space_time_ = new widgets::SpaceTimeView(this);
  add_dock("SpaceTimeDock", "Space-time (x, y, t)", space_time_, Qt::RightDockWidgetArea);
  add_dock("PipelinesDock", "Pipelines",
           new widgets::MessagePanel("No pipeline", "Pipeline options and results appear here.", this),
           Qt::LeftDockWidgetArea);
  log_view_ = new widgets::LogView(this);
  add_dock("LogDock", "Log", log_view_, Qt::BottomDockWidgetArea);
  tabifyDockWidget(docks_["PlotsDock"], docks_["LogDock"]);
  docks_["PlotsDock"]->raise();
  resizeDocks({docks_["SpaceTimeDock"]}, {480}, Qt::Horizontal);
  resizeDocks({docks_["PipelinesDock"]}, {260}, Qt::Horizontal);
  resizeDocks({docks_["TimelineDock"], docks_["PlotsDock"]}, {110, 220}, Qt::Vertical);
}

void MainWindow::build_menus() {
  QMenu* file = menuBar()->addMenu("&File");
  QAction* quit = file->addAction("&Quit", this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* view = menuBar()->addMenu("&View");
  for (const char* name : {"TimelineDock", "PlotsDock", "SpaceTimeDock", "PipelinesDock", "LogDock"})
    view->addAction(docks_[name]->toggleViewAction());
  view->addSeparator();
  view->addAction("Reset 3-D camera", this, [this] { space_time_->reset_camera(); });

  QMenu* modes = menuBar()->addMenu("&Mode");
  mode_actions_ = new QActionGroup(this);
  int key = Qt::Key_1;
  for (Mode m : {Mode::kInspect, Mode::kCalibrate, Mode::kAnnotate, Mode::kDemo}) {
    QString label = ModeName(m);
    label[0] = label[0].toUpper();
    QAction* a = modes->addAction(label);
    a->setCheckable(true);
    a->setData(static_cast<int>(m));
    a->setShortcut(QKeySequence(Qt::CTRL | key++));
    mode_actions_->addAction(a);
    connect(a, &QAction::triggered, this, [this, m] { set_mode(m); });
  }

  QMenu* help = menuBar()->addMenu("&Help");
  help->addAction("&About Saccade", this, &MainWindow::show_about);
}

void MainWindow::set_mode(Mode mode) {
  mode_ = mode;
  for (QAction* a : mode_actions_->actions()) a->setChecked(a->data().toInt() == static_cast<int>(mode));
  QString label = ModeName(mode);
  label[0] = label[0].toUpper();
  mode_label_->setText("Mode: " + label);
}

QDockWidget* MainWindow::dock(const QString& name) const { return docks_.value(name, nullptr); }

void MainWindow::show_about() {
  QMessageBox::about(this, "About Saccade",
                     QString("<b>Saccade %1</b><p>Analysis workstation for event cameras paired with RGB "
                             "cameras: timeline scrubbing, calibration, annotation, time-to-collision and "
                             "detection on one timeline.</p>")
                         .arg(kVersion));
}

}  // namespace saccade::app
