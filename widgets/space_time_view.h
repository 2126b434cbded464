// SpaceTimeView: the x-y-t view of events (VTK). Shows the sensor's x and y and a
// time axis around the playhead; callers give it geometry and the time window.
// The end of the time window is the playhead, drawn as a translucent plane.
#pragma once

#include <QColor>
#include <QRectF>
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
  // The labels drawn on the y axis (its two ends: it runs nearly along the line of
  // sight in the default view, where more print over each other). For tests.
  int y_axis_label_count() const;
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
  // Colour of the points: by polarity (Metavision's dark palette) or by time
  // (dark blue for the oldest to yellow at the playhead).
  enum class ColorMode { kPolarity, kTime };
  void set_color_mode(ColorMode mode);
  ColorMode color_mode() const { return color_mode_; }
  // The colour a point gets in a mode (the time ramp runs over the time window).
  QColor point_color(const Point& p) const;
  // A box track through the cloud: its rectangle (pixels) at sampled times (ms,
  // as the points), drawn as a prism (outlines at each sample, edges along time
  // and translucent sides). set_prisms replaces all of them.
  struct Prism {
    QColor color;
    std::vector<std::pair<float, QRectF>> samples;  // (t_ms, rect), in time order
  };
  void set_prisms(const std::vector<Prism>& prisms);
  size_t prism_count() const { return prisms_; }
  // A track through the cloud (x, y in pixels, t in ms as the points), drawn as
  // a line; empty removes it.
  void set_track(const std::vector<Point>& path);
  size_t track_points() const { return track_points_; }

  int sensor_width() const { return width_; }
  int sensor_height() const { return height_; }

 private:
  void update_axes();
  void update_playhead();
  double depth() const;
  double z_of(double t_ms) const;

  QVTKOpenGLNativeWidget* vtk_widget_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkCubeAxesActor> axes_;
  vtkSmartPointer<vtkPolyData> cloud_;
  vtkSmartPointer<vtkActor> cloud_actor_;
  vtkSmartPointer<vtkPolyData> track_;
  vtkSmartPointer<vtkActor> track_actor_;
  vtkSmartPointer<vtkPolyData> prism_edges_, prism_sides_, playhead_;
  vtkSmartPointer<vtkActor> prism_edges_actor_, prism_sides_actor_, playhead_actor_;
  std::vector<Point> shown_points_;
  ColorMode color_mode_ = ColorMode::kPolarity;
  size_t points_ = 0, track_points_ = 0, prisms_ = 0;
  int width_ = 640;
  int height_ = 480;
  double t0_ms_ = 0.0;
  double t1_ms_ = 33.0;
};

}  // namespace saccade::widgets
