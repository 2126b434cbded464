// MainWindow: wiring of the workstation's views, docks, menus and modes. Logic
// lives in controllers and widgets; this class only connects them.
#pragma once

#include <QMainWindow>
#include <QMap>
#include <memory>

#include "app/gui/app_options.h"

class QActionGroup;
class QDockWidget;
class QLabel;
class QProgressBar;
class QStackedWidget;
class QTimer;
class QToolButton;

namespace saccade {
struct Sequence;
}

namespace saccade::widgets {
class ImageView;
class LogView;
class PlotPanel;
class MessagePanel;
class SpaceTimeView;
}  // namespace saccade::widgets

namespace saccade::app {

class AnnotationController;
class AnnotationPanel;
class AnnotationTool;
class CalibrationWizard;
class RoiTool;
class DemoController;
class DetectionPanel;
class LiveController;
class RecentFiles;
class SequenceJob;
class SessionController;
class SourceWatcher;
class SequenceViews;
class TimelineController;
class TimelinePanel;
class TtcPanel;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  // Opens a session or recording in the background (progress in the status bar).
  void open_path(const QString& path);
  // Follows a recording that is still arriving: a growing file, or a network
  // stream (tcp://HOST:PORT), in Live mode (see LiveController).
  void open_live(const QString& input);
  // The next open_path follows its file live (--follow).
  void set_follow_next(bool on) { follow_next_ = on; }
  // Records the live stream from its start to this file (--record).
  void set_record_on_open(const QString& path) { record_on_open_ = path; }
  LiveController* live() const { return live_; }
  // Opens the built-in demo of `scenario`, generating it into the cache on first use.
  void open_demo(const QString& scenario);
  // The playhead to show once the sequence is loaded (default: 60 % into it).
  void set_start_time(qint64 t_us) { start_time_us_ = t_us; }
  // Sessions naming files outside their folder: open them without asking
  // (--allow-outside-paths). Without an interactive user (--quit) they are refused
  // instead of asked about.
  void set_allow_outside_paths(bool allow) { allow_outside_paths_ = allow; }
  void set_interactive(bool interactive);
  // After views()->set_stream_offset_us(role, ...): the timeline's frame ticks or
  // the sensor plots follow, and the session is marked modified (the menu's path).
  void stream_offset_changed(const std::string& role);
  bool loading() const;
  SequenceViews* views() const { return views_.get(); }
  TimelineController* timeline() const { return timeline_; }

  void set_mode(Mode mode);
  Mode mode() const { return mode_; }

  // Dock by object name ("TimelineDock", "PlotsDock", "SpaceTimeDock", "PipelinesDock", "LogDock").
  QDockWidget* dock(const QString& name) const;
  widgets::SpaceTimeView* space_time_view() const { return space_time_; }
  widgets::PlotPanel* plots() const { return plots_; }
  TtcPanel* ttc_panel() const { return ttc_panel_; }
  // Calibrate mode's wizard (the central area in that mode).
  CalibrationWizard* calibration() const { return calibration_; }
  DetectionPanel* detection_panel() const { return detection_panel_; }
  AnnotationController* annotations() const { return annotations_; }
  AnnotationPanel* annotation_panel() const { return annotation_panel_; }
  // The mouse tools of the event view (camera "event") and the RGB view ("rgb").
  AnnotationTool* annotation_tool(const std::string& camera) const;
  SourceWatcher* source_watcher() const { return watcher_; }
  // The workspace's session file: save, autosave, restore (File > Save session).
  SessionController* session() const { return session_; }
  // Demo mode's layout and File > Export video.
  DemoController* demo() const { return demo_; }
  void set_autosave(bool on);
  // Opens the current sequence again (File > Reload, F5), e.g. after its files changed.
  void reload();

 signals:
  // A load finished (`ok` false: it failed or was cancelled); the views are up to date.
  void ready(bool ok);

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  // Unsaved annotations: Save, Discard or Cancel (the journal keeps them either way until answered).
  void closeEvent(QCloseEvent* event) override;

 private:
  bool allow_outside_paths_ = false;
  bool interactive_ = true;
  bool follow_next_ = false;
  QString record_on_open_;
  LiveController* live_ = nullptr;
  QLabel* live_label_ = nullptr;
  QAction* record_action_ = nullptr;
  void build_live();  // main_window_live.cpp
  void open_stream_dialog();
  void toggle_recording();
  // File > Open of a file still being written: offers to follow it.
  bool offer_follow(const QString& path);
  void build_central();
  void build_docks();
  void build_menus();
  QDockWidget* add_dock(const QString& name, const QString& title, QWidget* content, Qt::DockWidgetArea area);
  void show_about();
  void on_loaded(std::shared_ptr<Sequence> seq);
  void on_failed(const QString& message);
  void choose_file();
  void build_annotation();
  void refresh_annotation_views();
  // The RGB frames' shift (session offset + rig) to every consumer, and the frame ticks.
  void frames_shift_changed();
  void refresh_sensor_plots();  // the IMU and odometry plots, at their shifted times
  void export_annotations();
  void import_annotations();

  Mode mode_ = Mode::kInspect;
  widgets::MessagePanel* event_panel_ = nullptr;
  widgets::MessagePanel* frame_panel_ = nullptr;
  widgets::ImageView* event_view_ = nullptr;
  widgets::ImageView* frame_view_ = nullptr;
  widgets::ImageView* depth_view_ = nullptr;
  QStackedWidget* event_stack_ = nullptr;
  QStackedWidget* frame_stack_ = nullptr;
  QStackedWidget* central_stack_ = nullptr;  // the views, or the calibration wizard
  CalibrationWizard* calibration_ = nullptr;
  QList<QDockWidget*> hidden_for_calibration_;  // docks Calibrate mode hid, shown again on leaving it
  int timeline_height_before_calibration_ = 0;
  QProgressBar* progress_ = nullptr;
  QToolButton* cancel_ = nullptr;
  SequenceJob* job_ = nullptr;
  SessionController* session_ = nullptr;
  DemoController* demo_ = nullptr;
  SourceWatcher* watcher_ = nullptr;
  QAction* reload_action_ = nullptr;
  QString current_path_;        // what is shown ("" for nothing, or the demo)
  bool current_allowed_outside_ = false;
  std::unique_ptr<SequenceViews> views_;
  qint64 start_time_us_ = -1;
  TimelineController* timeline_ = nullptr;
  RecentFiles* recent_ = nullptr;
  widgets::PlotPanel* plots_ = nullptr;
  QStackedWidget* plots_stack_ = nullptr;
  TimelinePanel* timeline_panel_ = nullptr;
  TtcPanel* ttc_panel_ = nullptr;
  DetectionPanel* detection_panel_ = nullptr;
  AnnotationController* annotations_ = nullptr;
  AnnotationPanel* annotation_panel_ = nullptr;
  RoiTool* roi_tool_ = nullptr;
  AnnotationTool* event_tool_ = nullptr;
  AnnotationTool* rgb_tool_ = nullptr;
  QTimer* cloud_timer_ = nullptr;  // throttles the 3-D rebuild while scrubbing
  widgets::SpaceTimeView* space_time_ = nullptr;
  widgets::LogView* log_view_ = nullptr;
  QLabel* mode_label_ = nullptr;
  QActionGroup* mode_actions_ = nullptr;
  QMap<QString, QDockWidget*> docks_;
};

}  // namespace saccade::app
