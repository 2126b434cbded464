// MainWindow: wiring of the workstation's views, docks, menus and modes. Logic
// lives in controllers and widgets; this class only connects them.
#pragma once

#include <QMainWindow>
#include <QMap>

#include "app/gui/app_options.h"

class QActionGroup;
class QDockWidget;
class QLabel;

namespace saccade::widgets {
class LogView;
class MessagePanel;
class SpaceTimeView;
}  // namespace saccade::widgets

namespace saccade::app {

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);

  void set_mode(Mode mode);
  Mode mode() const { return mode_; }

  // Dock by object name ("TimelineDock", "PlotsDock", "SpaceTimeDock", "PipelinesDock", "LogDock").
  QDockWidget* dock(const QString& name) const;
  widgets::SpaceTimeView* space_time_view() const { return space_time_; }

 private:
  void build_central();
  void build_docks();
  void build_menus();
  QDockWidget* add_dock(const QString& name, const QString& title, QWidget* content, Qt::DockWidgetArea area);
  void show_about();

  Mode mode_ = Mode::kInspect;
  widgets::MessagePanel* event_panel_ = nullptr;
  widgets::MessagePanel* frame_panel_ = nullptr;
  widgets::SpaceTimeView* space_time_ = nullptr;
  widgets::LogView* log_view_ = nullptr;
  QLabel* mode_label_ = nullptr;
  QActionGroup* mode_actions_ = nullptr;
  QMap<QString, QDockWidget*> docks_;
};

}  // namespace saccade::app
