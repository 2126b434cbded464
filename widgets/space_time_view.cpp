#include "widgets/space_time_view.h"

#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkUnsignedCharArray.h>
#include <vtkCubeAxesActor.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkProperty.h>
#include <vtkTextProperty.h>
#include <algorithm>

namespace saccade::widgets {

SpaceTimeView::SpaceTimeView(QWidget* parent)
    : QWidget(parent),
      vtk_widget_(new QVTKOpenGLNativeWidget(this)),
      window_(vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New()),
      renderer_(vtkSmartPointer<vtkRenderer>::New()),
      axes_(vtkSmartPointer<vtkCubeAxesActor>::New()),
      cloud_(vtkSmartPointer<vtkPolyData>::New()),
      cloud_actor_(vtkSmartPointer<vtkActor>::New()),
      track_(vtkSmartPointer<vtkPolyData>::New()),
      track_actor_(vtkSmartPointer<vtkActor>::New()) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(vtk_widget_);
  vtk_widget_->setRenderWindow(window_);
  window_->AddRenderer(renderer_);
  renderer_->SetBackground(0.118, 0.145, 0.204);  // Metavision dark background, 30,37,52
  renderer_->SetBackground2(0.07, 0.09, 0.13);
  renderer_->GradientBackgroundOn();

  axes_->SetCamera(renderer_->GetActiveCamera());
  axes_->SetXTitle("x (px)");
  axes_->SetYTitle("y (px)");
  axes_->SetZTitle("t (ms)");
  axes_->SetFlyModeToOuterEdges();
  axes_->SetGridLineLocation(vtkCubeAxesActor::VTK_GRID_LINES_FURTHEST);
  axes_->DrawXGridlinesOn();
  axes_->DrawYGridlinesOn();
  axes_->DrawZGridlinesOn();
  for (int i = 0; i < 3; ++i) {
    axes_->GetTitleTextProperty(i)->SetColor(0.85, 0.88, 0.93);
    axes_->GetLabelTextProperty(i)->SetColor(0.7, 0.75, 0.85);
  }
  axes_->GetXAxesLinesProperty()->SetColor(0.6, 0.65, 0.75);
  axes_->GetYAxesLinesProperty()->SetColor(0.6, 0.65, 0.75);
  axes_->GetZAxesLinesProperty()->SetColor(0.6, 0.65, 0.75);
  renderer_->AddActor(axes_);
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(cloud_);
  cloud_actor_->SetMapper(mapper);
  cloud_actor_->GetProperty()->SetPointSize(2);
  renderer_->AddActor(cloud_actor_);
  auto track_mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  track_mapper->SetInputData(track_);
  track_actor_->SetMapper(track_mapper);
  track_actor_->GetProperty()->SetColor(1.0, 0.376, 0.25);  // the detections' orange
  track_actor_->GetProperty()->SetLineWidth(4);
  renderer_->AddActor(track_actor_);
  update_axes();
  reset_camera();
}

SpaceTimeView::~SpaceTimeView() = default;

void SpaceTimeView::set_sensor_size(int width, int height) {
  width_ = std::max(1, width);
  height_ = std::max(1, height);
  update_axes();
}

void SpaceTimeView::set_time_window_ms(double t0_ms, double t1_ms) {
  t0_ms_ = t0_ms;
  t1_ms_ = std::max(t1_ms, t0_ms + 1e-3);
  update_axes();
}

void SpaceTimeView::update_axes() {
  // The time axis is drawn as long as the sensor's larger side, labelled in ms.
  const double depth = std::max(width_, height_);
  axes_->SetBounds(0, width_, 0, height_, 0, depth);
  axes_->SetXAxisRange(0, width_);
  axes_->SetYAxisRange(0, height_);
  axes_->SetZAxisRange(t0_ms_, t1_ms_);
  window_->Render();
}

void SpaceTimeView::reset_camera() {
  // Look at the box from the front-right, slightly above, like a space-time plot in a paper.
  vtkCamera* cam = renderer_->GetActiveCamera();
  const double depth = std::max(width_, height_);
  cam->SetFocalPoint(width_ * 0.5, height_ * 0.5, depth * 0.5);
  cam->SetPosition(width_ * 0.5, height_ * 0.5, depth * 0.5 + 3 * depth);
  cam->SetViewUp(0, 1, 0);
  cam->Azimuth(-50);
  cam->Elevation(25);
  cam->OrthogonalizeViewUp();
  renderer_->ResetCamera(0, width_, 0, height_, 0, depth);
  cam->Zoom(0.8);
  window_->Render();
}

void SpaceTimeView::render() { window_->Render(); }

void SpaceTimeView::set_points(const std::vector<Point>& pts) {
  // Time runs along the depth axis, scaled so the window is as deep as the sensor is wide.
  const double depth = std::max(width_, height_);
  const double scale = depth / std::max(1e-6, t1_ms_ - t0_ms_);
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetNumberOfComponents(3);
  points->SetNumberOfPoints(static_cast<vtkIdType>(pts.size()));
  colors->SetNumberOfTuples(static_cast<vtkIdType>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) {
    const Point& p = pts[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x, height_ - p.y, (p.t_ms - t0_ms_) * scale);
    // Metavision dark palette: ON white, OFF blue.
    const unsigned char on[3] = {255, 255, 255}, off[3] = {64, 126, 200};
    colors->SetTypedTuple(static_cast<vtkIdType>(i), p.on ? on : off);
    verts->InsertNextCell(1);
    verts->InsertCellPoint(static_cast<vtkIdType>(i));
  }
  cloud_->SetPoints(points);
  cloud_->SetVerts(verts);
  cloud_->GetPointData()->SetScalars(colors);
  cloud_->Modified();
  points_ = pts.size();
  window_->Render();
}

void SpaceTimeView::set_track(const std::vector<Point>& path) {
  const double depth = std::max(width_, height_);
  const double scale = depth / std::max(1e-6, t1_ms_ - t0_ms_);
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  points->SetNumberOfPoints(static_cast<vtkIdType>(path.size()));
  for (size_t i = 0; i < path.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), path[i].x, height_ - path[i].y, (path[i].t_ms - t0_ms_) * scale);
  if (path.size() >= 2) {
    lines->InsertNextCell(static_cast<vtkIdType>(path.size()));
    for (size_t i = 0; i < path.size(); ++i) lines->InsertCellPoint(static_cast<vtkIdType>(i));
  }
  track_->SetPoints(points);
  track_->SetLines(lines);
  track_->Modified();
  track_points_ = path.size() >= 2 ? path.size() : 0;
  window_->Render();
}

}  // namespace saccade::widgets
