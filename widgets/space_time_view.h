// SpaceTimeView: the x-y-t view of events (VTK). Shows the sensor's x and y and a
// time axis around the playhead; callers give it geometry and the time window.
#pragma once

#include <QWidget>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

class QVTKOpenGLNativeWidget;
class vtkCubeAxesActor;
class vtkGenericOpenGLRenderWindow;
class vtkRenderer;

namespace saccade::widgets {

class SpaceTimeView : public QWidget {
  Q_OBJECT
 public:
  explicit SpaceTimeView(QWidget* parent = nullptr);
  ~SpaceTimeView() override;

  // Sensor size in pixels (x and y axes).
  void set_sensor_size(int width, int height);
  // Time axis range in milliseconds, shown along the depth axis.
  void set_time_window_ms(double t0_ms, double t1_ms);
  void reset_camera();
  // Renders now (for screenshots and tests).
  void render();

  int sensor_width() const { return width_; }
  int sensor_height() const { return height_; }

 private:
  void update_axes();

  QVTKOpenGLNativeWidget* vtk_widget_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkCubeAxesActor> axes_;
  int width_ = 640;
  int height_ = 480;
  double t0_ms_ = 0.0;
  double t1_ms_ = 33.0;
};

}  // namespace saccade::widgets
