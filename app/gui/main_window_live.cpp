// MainWindow's wiring of live sources: File > Open stream / Follow / Record,
// the Live state in the status bar, Back to live, and the live pipelines.
#include <QAction>
#include <QActionGroup>
#include <QDateTime>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QStatusBar>
#include <QToolButton>

#include "app/gui/detection_panel.h"
#include "app/gui/live_controller.h"
#include "app/gui/main_window.h"
#include "app/gui/timeline_controller.h"
#include "app/gui/timeline_panel.h"
#include "app/gui/ttc_panel.h"
#include "engine/core/log.h"
#include "engine/live/net.h"
#include "widgets/image_view.h"
#include "widgets/plot_panel.h"
#include "widgets/timeline_widget.h"

namespace saccade::app {

void MainWindow::build_live() {
  live_ = new LiveController(timeline_, timeline_panel_->timeline(), plots_, this);
  live_label_ = new QLabel(this);
  live_label_->setObjectName("LiveState");
  live_label_->hide();
  statusBar()->addPermanentWidget(live_label_);
  connect(live_, &LiveController::sequence_ready, this, [this](std::shared_ptr<Sequence> seq) {
    on_loaded(std::move(seq));
    if (!record_on_open_.isEmpty()) {
      const Status st = live_->start_recording(record_on_open_, /*from_start=*/true);
      if (!st.ok()) statusBar()->showMessage(QString::fromStdString(st.message()), 8000);
      record_on_open_.clear();
    }
    if (record_action_) record_action_->setChecked(live_->recording());
  });
  connect(live_, &LiveController::failed, this, &MainWindow::on_failed);
  connect(live_, &LiveController::message, this, [this](const QString& text, bool error) {
    // An error stays in the status bar a while: a note that follows it goes to the log only.
    static QElapsedTimer since_error;
    if (error) since_error.restart();
    if (error || !since_error.isValid() || since_error.elapsed() > 8000) statusBar()->showMessage(text, error ? 15000 : 6000);
    (error ? LogWarn("{}", text.toStdString()) : LogInfo("{}", text.toStdString()));
  });
  connect(live_, &LiveController::state_changed, this, [this](const QString& text) {
    live_label_->setText(text);
    live_label_->setVisible(!text.isEmpty());
    const bool bad = text.startsWith("stream stalled") || text.startsWith("reconnecting") || text.startsWith("stopped on");
    live_label_->setStyleSheet(text.startsWith("LIVE") ? "color: rgb(255, 96, 96); font-weight: bold;"
                               : bad                   ? "color: rgb(255, 170, 80);"
                                                       : "");
  });
  connect(live_, &LiveController::ended, this, [this](const QString& why) {
    if (record_action_) record_action_->setChecked(false);
    statusBar()->showMessage("The live source ended: " + why, 8000);
  });
  connect(timeline_, &TimelineController::live_changed, this, [this](bool on) {
    ttc_panel_->set_live(on);
    detection_panel_->set_live(on);
    plots_->set_min_redraw_ms(on ? 40 : 0);  // the range scrolls every frame while live
    if (!on) plots_->set_visible(timeline_->visible().begin_us, timeline_->visible().end_us);
  });
  // Latency: arrival to the event view's paint, and to the TTC estimate on screen.
  connect(event_view_, &widgets::ImageView::painted, live_, &LiveController::note_painted);
  connect(ttc_panel_, &TtcPanel::playhead_shown, live_, &LiveController::note_ttc_shown);

  QMenu* file = menuBar()->actions().front()->menu();
  QAction* before = nullptr;
  for (QAction* a : file->actions())
    if (a->text() == "Re&load") before = a;
  QAction* stream = new QAction("Open &stream (tcp://)...", this);
  stream->setObjectName("open-stream");
  connect(stream, &QAction::triggered, this, &MainWindow::open_stream_dialog);
  QAction* follow = new QAction("&Follow a growing file...", this);
  follow->setObjectName("follow-file");
  connect(follow, &QAction::triggered, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, "Follow a recording that is being written", QString(),
                                                      "Recordings (*.raw *.aedat4 *.aedat *.csv *.txt);;All files (*)");
    if (!path.isEmpty()) open_live(path);
  });
  record_action_ = new QAction("&Record stream...", this);
  record_action_->setObjectName("record-stream");
  record_action_->setCheckable(true);
  connect(record_action_, &QAction::triggered, this, &MainWindow::toggle_recording);
  file->insertAction(before, stream);
  file->insertAction(before, follow);
  file->insertAction(before, record_action_);
  QAction* back = new QAction("Back to &live", this);
  back->setObjectName("back-to-live");
  back->setShortcut(QKeySequence("Ctrl+L"));
  back->setEnabled(false);
  connect(back, &QAction::triggered, timeline_, &TimelineController::back_to_live);
  connect(timeline_, &TimelineController::live_available_changed, back, &QAction::setEnabled);
  addAction(back);
  for (QAction* a : menuBar()->actions()) {
    if (a->text() != "&View" || !a->menu()) continue;
    a->menu()->addSeparator();
    a->menu()->addAction(back);
    // How much of the newest data Live mode shows on the timeline and the plots.
    QMenu* history = a->menu()->addMenu("Live &history");
    auto* group = new QActionGroup(history);
    for (int s : {2, 5, 10, 30, 60}) {
      QAction* h = history->addAction(QString("Last %1 s").arg(s));
      h->setObjectName(QString("live-history-%1s").arg(s));
      h->setCheckable(true);
      h->setChecked(s * 1'000'000LL == timeline_->history_us());
      group->addAction(h);
      connect(h, &QAction::triggered, this, [this, s] { timeline_->set_history_us(s * 1'000'000LL); });
    }
  }
}

void MainWindow::open_live(const QString& input) {
  live::LiveOptions o;
  const Status st = live_->start(input, o);
  if (!st.ok()) {
    on_failed(QString::fromStdString(st.message()));
    return;
  }
  statusBar()->showMessage("Waiting for the first events from " + input);
  LogInfo("following {}", input.toStdString());
}

void MainWindow::open_stream_dialog() {
  bool ok = false;
  const QString url = QInputDialog::getText(this, "Open a network event stream",
                                            "Address (DV's AEDAT 4.0 output, or RAW EVT 2.0 / 3.0 words):",
                                            QLineEdit::Normal, "tcp://127.0.0.1:7777", &ok);
  if (!ok || url.isEmpty()) return;
  if (auto a = live::ParseTcpUrl(url.toStdString()); !a.ok()) {
    QMessageBox::warning(this, "Open stream", QString::fromStdString(a.status().message()));
    return;
  }
  open_live(url);
}

void MainWindow::toggle_recording() {
  if (live_->recording()) {
    (void)live_->stop_recording();
    record_action_->setChecked(false);
    return;
  }
  if (!live_->active()) {
    record_action_->setChecked(false);
    statusBar()->showMessage("Record stream: open a stream or follow a file first", 8000);
    return;
  }
  const QString path = QFileDialog::getSaveFileName(this, "Record the stream to", "recording.raw",
                                                    "RAW EVT 2.0 (*.raw);;CSV (*.csv);;HDF5 (*.h5)");
  if (path.isEmpty()) {
    record_action_->setChecked(false);
    return;
  }
  const Status st = live_->start_recording(path);
  record_action_->setChecked(st.ok());
  if (!st.ok()) statusBar()->showMessage(QString::fromStdString(st.message()), 8000);
}

bool MainWindow::offer_follow(const QString& path) {
  if (!interactive_) return false;
  const QFileInfo fi(path);
  // Written to in the last few seconds: probably a recording in progress.
  if (!fi.isFile() || fi.lastModified().msecsTo(QDateTime::currentDateTime()) > 3000) return false;
  const auto answer = QMessageBox::question(
      this, "A recording in progress?",
      fi.fileName() + " was written to a moment ago. Follow it live (the view grows as the file does)?",
      QMessageBox::Yes | QMessageBox::No, QMessageBox::Yes);
  if (answer != QMessageBox::Yes) return false;
  open_live(path);
  return true;
}

}  // namespace saccade::app
