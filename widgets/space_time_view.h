// SpaceTimeView: the x-y-t view of events (VTK). Shows the sensor's x and y and a
// time axis around the playhead; callers give it geometry and the time window.
#pragma once

#include <QWidget>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include <vector>

class QVTKOpenGLNativeWidget;
class vtkActor;
class vtkPolyData;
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

  // The events to draw: x, y in pixels, t in ms inside the time window, polarity.
  struct Point {
    float x, y, t_ms;
    bool on;
  };
  void set_points(const std::vector<Point>& points);
  size_t point_count() const { return points_; }
  // A track through the cloud (x, y in pixels, t in ms as the points), drawn as
  // a line; empty removes it.
  void set_track(const std::vector<Point>& path);
  size_t track_points() const { return track_points_; }

  int sensor_width() const { return width_; }
  int sensor_height() const { return height_; }

 private:
  void update_axes();

  QVTKOpenGLNativeWidget* vtk_widget_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkCubeAxesActor> axes_;
  vtkSmartPointer<vtkPolyData> cloud_;
  vtkSmartPointer<vtkActor> cloud_actor_;
  vtkSmartPointer<vtkPolyData> track_;
  vtkSmartPointer<vtkActor> track_actor_;
  size_t points_ = 0, track_points_ = 0;
  int width_ = 640;
  int height_ = 480;
  double t0_ms_ = 0.0;
  double t1_ms_ = 33.0;
};

}  // namespace saccade::widgets
