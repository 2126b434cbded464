#include "widgets/space_time_view.h"

#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkUnsignedCharArray.h>
#include <QString>
#include <vtkCubeAxesActor.h>
#include <vtkStringArray.h>
#include <string>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkProperty.h>
#include <vtkTextProperty.h>
#include <algorithm>
#include <cmath>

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
      track_actor_(vtkSmartPointer<vtkActor>::New()),
      prism_edges_(vtkSmartPointer<vtkPolyData>::New()),
      prism_sides_(vtkSmartPointer<vtkPolyData>::New()),
      playhead_(vtkSmartPointer<vtkPolyData>::New()),
      prism_edges_actor_(vtkSmartPointer<vtkActor>::New()),
      prism_sides_actor_(vtkSmartPointer<vtkActor>::New()),
      playhead_actor_(vtkSmartPointer<vtkActor>::New()) {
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
  axes_->SetYTitle("y");  // short: the cube's vertical edge runs beside it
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
  // Each poly data drawn by its own actor.
  const auto add = [this](vtkPolyData* data, vtkActor* actor) {
    auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
    m->SetInputData(data);
    actor->SetMapper(m);
    renderer_->AddActor(actor);
  };
  add(cloud_, cloud_actor_);
  cloud_actor_->GetProperty()->SetPointSize(2);
  add(track_, track_actor_);
  track_actor_->GetProperty()->SetColor(1.0, 0.376, 0.25);  // the detections' orange
  track_actor_->GetProperty()->SetLineWidth(4);
  // Box prisms: coloured edges, and sides at low opacity so the events inside stay visible.
  add(prism_edges_, prism_edges_actor_);
  prism_edges_actor_->GetProperty()->SetLineWidth(2);
  add(prism_sides_, prism_sides_actor_);
  prism_sides_actor_->GetProperty()->SetOpacity(0.18);
  add(playhead_, playhead_actor_);
  playhead_actor_->GetProperty()->SetColor(0.95, 0.78, 0.25);  // the timeline's playhead colour
  playhead_actor_->GetProperty()->SetOpacity(0.15);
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
  const double depth = this->depth();
  axes_->SetBounds(0, width_, 0, height_, 0, depth);
  axes_->SetXAxisRange(0, width_);
  axes_->SetYAxisRange(0, height_);
  axes_->SetZAxisRange(t0_ms_, t1_ms_);
  // The y axis runs nearly along the line of sight in the default view, where its
  // tick labels print over each other: its extent goes into the title instead.
  auto ends = vtkSmartPointer<vtkStringArray>::New();
  ends->InsertNextValue("0");
  ends->InsertNextValue(std::to_string(static_cast<int>(height_)));
  axes_->SetAxisLabels(1, ends);
  axes_->SetYAxisTickVisibility(false);  // its ticks would cross the title; the ends are labelled
  axes_->SetYAxisMinorTickVisibility(false);
  update_playhead();
  window_->Render();
}

int SpaceTimeView::y_axis_label_count() const {
  vtkStringArray* labels = axes_->GetAxisLabels(1);
  return labels ? static_cast<int>(labels->GetNumberOfValues()) : -1;
}

double SpaceTimeView::depth() const { return std::max(width_, height_); }

double SpaceTimeView::z_of(double t_ms) const { return (t_ms - t0_ms_) * depth() / std::max(1e-6, t1_ms_ - t0_ms_); }

void SpaceTimeView::update_playhead() {
  // The sensor's rectangle at the end of the window.
  auto points = vtkSmartPointer<vtkPoints>::New();
  const double z = depth();
  points->InsertNextPoint(0, 0, z);
  points->InsertNextPoint(width_, 0, z);
  points->InsertNextPoint(width_, height_, z);
  points->InsertNextPoint(0, height_, z);
  auto quad = vtkSmartPointer<vtkCellArray>::New();
  quad->InsertNextCell(4);
  for (vtkIdType i = 0; i < 4; ++i) quad->InsertCellPoint(i);
  playhead_->SetPoints(points);
  playhead_->SetPolys(quad);
  playhead_->Modified();
}

void SpaceTimeView::set_color_mode(ColorMode mode) {
  if (mode == color_mode_) return;
  color_mode_ = mode;
  set_points(std::vector<Point>(shown_points_));
}

QColor SpaceTimeView::point_color(const Point& p) const {
  if (color_mode_ == ColorMode::kPolarity) return p.on ? QColor(255, 255, 255) : QColor(64, 126, 200);
  // A ramp close to viridis: dark blue, teal, green, yellow.
  static const QColor stops[] = {QColor(68, 1, 84), QColor(59, 82, 139), QColor(33, 145, 140), QColor(94, 201, 98),
                                 QColor(253, 231, 37)};
  const double f = std::clamp((p.t_ms - t0_ms_) / std::max(1e-6, t1_ms_ - t0_ms_), 0.0, 1.0) * 4;
  const int k = std::min(3, static_cast<int>(f));
  const double u = f - k;
  const QColor &a = stops[k], &b = stops[k + 1];
  return QColor(static_cast<int>(std::lround(a.red() + u * (b.red() - a.red()))),
                static_cast<int>(std::lround(a.green() + u * (b.green() - a.green()))),
                static_cast<int>(std::lround(a.blue() + u * (b.blue() - a.blue()))));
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
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetNumberOfComponents(3);
  points->SetNumberOfPoints(static_cast<vtkIdType>(pts.size()));
  colors->SetNumberOfTuples(static_cast<vtkIdType>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) {
    const Point& p = pts[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x, height_ - p.y, z_of(p.t_ms));
    const QColor c = point_color(p);
    const unsigned char rgb[3] = {static_cast<unsigned char>(c.red()), static_cast<unsigned char>(c.green()),
                                  static_cast<unsigned char>(c.blue())};
    colors->SetTypedTuple(static_cast<vtkIdType>(i), rgb);
    verts->InsertNextCell(1);
    verts->InsertCellPoint(static_cast<vtkIdType>(i));
  }
  cloud_->SetPoints(points);
  cloud_->SetVerts(verts);
  cloud_->GetPointData()->SetScalars(colors);
  cloud_->Modified();
  points_ = pts.size();
  shown_points_ = pts;
  window_->Render();
}

void SpaceTimeView::set_prisms(const std::vector<Prism>& prisms) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  auto quads = vtkSmartPointer<vtkCellArray>::New();
  auto line_colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  auto quad_colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  line_colors->SetNumberOfComponents(3);
  quad_colors->SetNumberOfComponents(3);
  prisms_ = 0;
  for (const Prism& prism : prisms) {
    if (prism.samples.empty()) continue;
    ++prisms_;
    const unsigned char rgb[3] = {static_cast<unsigned char>(prism.color.red()),
                                  static_cast<unsigned char>(prism.color.green()),
                                  static_cast<unsigned char>(prism.color.blue())};
    // Four corners per sample, in the view's coordinates (y up).
    const vtkIdType first = points->GetNumberOfPoints();
    for (const auto& [t_ms, r] : prism.samples) {
      const double z = z_of(t_ms);
      points->InsertNextPoint(r.left(), height_ - r.top(), z);
      points->InsertNextPoint(r.right(), height_ - r.top(), z);
      points->InsertNextPoint(r.right(), height_ - r.bottom(), z);
      points->InsertNextPoint(r.left(), height_ - r.bottom(), z);
    }
    const auto corner = [first](size_t sample, int c) { return first + static_cast<vtkIdType>(sample * 4 + c); };
    const size_t n = prism.samples.size();
    // The outlines of the first and last samples (the box's ends) ...
    for (size_t k : {size_t{0}, n - 1}) {
      lines->InsertNextCell(5);
      for (int c = 0; c <= 4; ++c) lines->InsertCellPoint(corner(k, c % 4));
      line_colors->InsertNextTypedTuple(rgb);
      if (n == 1) break;
    }
    if (n < 2) continue;
    // ... the corners' paths along time, and the sides between consecutive samples.
    for (int c = 0; c < 4; ++c) {
      lines->InsertNextCell(static_cast<vtkIdType>(n));
      for (size_t k = 0; k < n; ++k) lines->InsertCellPoint(corner(k, c));
      line_colors->InsertNextTypedTuple(rgb);
    }
    for (size_t k = 0; k + 1 < n; ++k)
      for (int c = 0; c < 4; ++c) {
        quads->InsertNextCell(4);
        quads->InsertCellPoint(corner(k, c));
        quads->InsertCellPoint(corner(k, (c + 1) % 4));
        quads->InsertCellPoint(corner(k + 1, (c + 1) % 4));
        quads->InsertCellPoint(corner(k + 1, c));
        quad_colors->InsertNextTypedTuple(rgb);
      }
  }
  prism_edges_->SetPoints(points);
  prism_edges_->SetLines(lines);
  prism_edges_->GetCellData()->SetScalars(line_colors);
  prism_edges_->Modified();
  prism_sides_->SetPoints(points);
  prism_sides_->SetPolys(quads);
  prism_sides_->GetCellData()->SetScalars(quad_colors);
  prism_sides_->Modified();
  window_->Render();
}

void SpaceTimeView::set_track(const std::vector<Point>& path) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  points->SetNumberOfPoints(static_cast<vtkIdType>(path.size()));
  for (size_t i = 0; i < path.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), path[i].x, height_ - path[i].y, z_of(path[i].t_ms));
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
