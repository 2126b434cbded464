// DemoController: Demo mode's presentation layout and the video export.
//
// Demo mode shows the event view, the RGB view, the plots and the timeline with
// larger labels, hides the working docks, goes full screen and plays in a loop
// (the last two only with a user at the screen); leaving it restores the layout.
// Export video writes the window as shown, frame by frame over the in/out range,
// to an MP4 (OpenCV VideoWriter) at a chosen frame rate and slow-motion factor.
#pragma once

#include <QByteArray>
#include <QObject>
#include <QString>
#include <functional>

#include "engine/core/status.h"

namespace saccade::widgets {
class ImageView;
}

namespace saccade::app {

class MainWindow;

struct VideoExportOptions {
  QString path;              // .mp4 (or any container OpenCV's FFmpeg backend knows)
  double fps = 30;           // frames per second of the video
  double slow_motion = 1;    // 10: the video lasts ten times the sequence time
  qint64 from_us = 0, to_us = 0;
};

// Frames in the video: the range's duration times slow_motion, at fps (at least one).
int VideoFrameCount(const VideoExportOptions& o);

class DemoController : public QObject {
  Q_OBJECT
 public:
  DemoController(MainWindow* window, widgets::ImageView* events, widgets::ImageView* frames);
  // `interactive`: also full screen and auto-play with loop.
  void enter(bool interactive);
  void leave();
  bool active() const { return active_; }

  // Writes the video; `progress(fraction)` returning false cancels (the partial
  // file is removed). The playhead comes back to where it was.
  Status export_video(const VideoExportOptions& options, const std::function<bool(double)>& progress);
  // File > Export video: asks for the file, frame rate and slow motion; a
  // progress dialog with Cancel.
  void export_video_dialog();

 private:
  MainWindow* w_;
  widgets::ImageView* events_;
  widgets::ImageView* frames_;
  bool active_ = false;
  bool was_full_screen_ = false;
  QByteArray saved_state_;
};

}  // namespace saccade::app
