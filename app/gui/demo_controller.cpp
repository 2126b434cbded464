#include "app/gui/demo_controller.h"
#include "engine/core/media.h"

#include <QApplication>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFormLayout>
#include <QMessageBox>
#include <QProgressDialog>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "app/gui/main_window.h"
#include "app/gui/timeline_controller.h"
#include "engine/core/log.h"
#include "widgets/image_view.h"
#include "widgets/plot_panel.h"

namespace saccade::app {

namespace {
constexpr double kDemoTextScale = 1.5;
const char* const kWorkDocks[] = {"PipelinesDock", "SpaceTimeDock", "AnnotationsDock", "LogDock"};
}  // namespace

int VideoFrameCount(const VideoExportOptions& o) {
  const double seconds = std::max<qint64>(0, o.to_us - o.from_us) * 1e-6 * o.slow_motion;
  return std::max(1, static_cast<int>(std::ceil(seconds * o.fps - 1e-9)));
}

DemoController::DemoController(MainWindow* window, widgets::ImageView* events, widgets::ImageView* frames)
    : QObject(window), w_(window), events_(events), frames_(frames) {}

void DemoController::enter(bool interactive) {
  if (active_) return;
  active_ = true;
  saved_state_ = w_->saveState();
  for (const char* name : kWorkDocks)
    if (QDockWidget* d = w_->dock(name)) d->hide();
  for (const char* name : {"TimelineDock", "PlotsDock"})
    if (QDockWidget* d = w_->dock(name)) d->show();
  if (QDockWidget* plots = w_->dock("PlotsDock")) plots->raise();
  events_->set_text_scale(kDemoTextScale);
  frames_->set_text_scale(kDemoTextScale);
  w_->plots()->set_text_scale(kDemoTextScale);
  was_full_screen_ = w_->isFullScreen();
  if (interactive) {
    w_->showFullScreen();
    w_->timeline()->set_loop(true);
    w_->timeline()->play();
  }
}

void DemoController::leave() {
  if (!active_) return;
  active_ = false;
  w_->timeline()->pause();
  w_->restoreState(saved_state_);
  events_->set_text_scale(1.0);
  frames_->set_text_scale(1.0);
  w_->plots()->set_text_scale(1.0);
  if (!was_full_screen_ && w_->isFullScreen()) w_->showNormal();
}

Status DemoController::export_video(const VideoExportOptions& o, const std::function<bool(double)>& progress) {
  if (!(o.fps > 0 && o.fps <= 240)) return Status::InvalidArgument("the frame rate must be in (0, 240] frames/s");
  if (!(o.slow_motion >= 0.001 && o.slow_motion <= 10000))
    return Status::InvalidArgument("the slow-motion factor must be in [0.001, 10000]");
  if (o.to_us <= o.from_us) return Status::InvalidArgument("the in/out range is empty");
  TimelineController* tl = w_->timeline();
  const qint64 was = tl->time();
  tl->pause();
  // Even sizes: most H.264 / MPEG-4 encoders need them.
  const QSize size(w_->width() & ~1, w_->height() & ~1);
  const QString part = o.path + ".part." + (QFileInfo(o.path).suffix().isEmpty() ? "mp4" : QFileInfo(o.path).suffix());
  auto video = media::CreateVideo(part.toStdString(), "mp4v", o.fps, cv::Size(size.width(), size.height()));
  if (!video.ok()) return video.status();
  media::VideoWriter& writer = **video;
  const int n = VideoFrameCount(o);
  const double step_us = 1e6 / o.fps / o.slow_motion;
  Status st;
  for (int i = 0; i < n; ++i) {
    tl->seek(o.from_us + static_cast<qint64>(std::llround(i * step_us)));
    QApplication::processEvents();  // the views and plots paint the new time
    const QImage shot = w_->grab().toImage().convertToFormat(QImage::Format_RGB888).copy(QRect(QPoint(0, 0), size));
    cv::Mat rgb(shot.height(), shot.width(), CV_8UC3, const_cast<uchar*>(shot.constBits()),
                static_cast<size_t>(shot.bytesPerLine()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    if (!writer.write(bgr)) {
      st = Status::IoError(o.path.toStdString() + ": the encoder refused frame " + std::to_string(i));
      break;
    }
    if (progress && !progress(static_cast<double>(i + 1) / n)) {
      st = Status::Cancelled("video export cancelled");
      break;
    }
  }
  video->reset();  // closes the file
  tl->seek(was);
  if (st.ok()) {
    QFile::remove(o.path);
    if (!QFile::rename(part, o.path)) st = Status::IoError(o.path.toStdString() + ": cannot write the video");
  }
  if (!st.ok()) QFile::remove(part);
  else LogInfo("wrote {} frames to {}", n, o.path.toStdString());
  return st;
}

void DemoController::export_video_dialog() {
  const TimeRange io = w_->timeline()->in_out();
  QDialog d(w_);
  d.setWindowTitle("Export video");
  auto* form = new QFormLayout(&d);
  auto* fps = new QDoubleSpinBox(&d);
  fps->setRange(1, 240);
  fps->setValue(30);
  fps->setSuffix(" frames/s");
  auto* slow = new QDoubleSpinBox(&d);
  slow->setRange(0.001, 10000);
  slow->setDecimals(3);
  slow->setValue(1);
  slow->setSuffix(" x slower");
  form->addRow(QString("Range: %1 s to %2 s (in / out)").arg(io.begin_us * 1e-6, 0, 'f', 3).arg(io.end_us * 1e-6, 0, 'f', 3),
               static_cast<QWidget*>(nullptr));
  form->addRow("Frame rate", fps);
  form->addRow("Slow motion", slow);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &d);
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, &d, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, &d, &QDialog::reject);
  if (d.exec() != QDialog::Accepted) return;
  VideoExportOptions o;
  o.fps = fps->value();
  o.slow_motion = slow->value();
  o.from_us = io.begin_us;
  o.to_us = io.end_us;
  o.path = QFileDialog::getSaveFileName(w_, "Export video", "saccade.mp4", "MP4 video (*.mp4)");
  if (o.path.isEmpty()) return;
  if (QFileInfo(o.path).suffix().isEmpty()) o.path += ".mp4";
  const int n = VideoFrameCount(o);
  QProgressDialog bar("Writing " + QString::number(n) + " frames to " + o.path, "Cancel", 0, n, w_);
  bar.setWindowModality(Qt::WindowModal);
  bar.setMinimumDuration(0);
  const Status st = export_video(o, [&](double f) {
    bar.setValue(static_cast<int>(std::lround(f * n)));
    return !bar.wasCanceled();
  });
  bar.reset();
  if (!st.ok() && st.code() != StatusCode::kCancelled)
    QMessageBox::warning(w_, "Export video", QString::fromStdString(st.message()));
}

}  // namespace saccade::app
