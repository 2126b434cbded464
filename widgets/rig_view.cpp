#include "widgets/rig_view.h"

#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <QVBoxLayout>
#include <algorithm>
#include <array>

namespace saccade::widgets {

namespace {

struct Builder {
  vtkSmartPointer<vtkPoints> lp = vtkSmartPointer<vtkPoints>::New(),
                             fp = vtkSmartPointer<vtkPoints>::New();
  vtkSmartPointer<vtkCellArray> lines = vtkSmartPointer<vtkCellArray>::New(),
                                polys = vtkSmartPointer<vtkCellArray>::New();
  vtkSmartPointer<vtkUnsignedCharArray> lc = vtkSmartPointer<vtkUnsignedCharArray>::New(),
                                        fc = vtkSmartPointer<vtkUnsignedCharArray>::New();
  Builder() {
    lc->SetNumberOfComponents(3);
    fc->SetNumberOfComponents(4);
  }
  void line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const QColor& c) {
    const vtkIdType ids[2] = {lp->InsertNextPoint(a.data()), lp->InsertNextPoint(b.data())};
    lines->InsertNextCell(2, ids);
    lc->InsertNextTuple3(c.red(), c.green(), c.blue());
  }
  void quad(const std::array<Eigen::Vector3d, 4>& q, const QColor& c, int alpha) {
    vtkIdType ids[4];
    for (int k = 0; k < 4; ++k) ids[k] = fp->InsertNextPoint(q[k].data());
    polys->InsertNextCell(4, ids);
    fc->InsertNextTuple4(c.red(), c.green(), c.blue(), alpha);
    for (int k = 0; k < 4; ++k) line(q[k], q[(k + 1) % 4], c);
  }
  // A camera's frustum: its centre and the image corners at `depth`, posed by world_from_camera.
  void frustum(const CameraModel& cam, const RigidTransform& world_from_camera, double depth,
               const QColor& c) {
    const Eigen::Vector3d o = world_from_camera.apply(Eigen::Vector3d::Zero());
    std::array<Eigen::Vector3d, 4> q;
    const double w = cam.width(), h = cam.height();
    const std::array<Eigen::Vector2d, 4> px = {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
                                               Eigen::Vector2d(w, h), Eigen::Vector2d(0, h)};
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d ray((px[k].x() - cam.cx()) / cam.fx(),
                                (px[k].y() - cam.cy()) / cam.fy(), 1.0);
      q[k] = world_from_camera.apply(ray * depth);
      line(o, q[k], c);
    }
    quad(q, c, 50);
  }
};

}  // namespace

QColor RigView::PoseColor(int i) { return QColor::fromHsv((i * 47) % 360, 170, 235); }

RigView::RigView(QWidget* parent)
    : QWidget(parent),
      vtk_widget_(new QVTKOpenGLNativeWidget(this)),
      window_(vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New()),
      renderer_(vtkSmartPointer<vtkRenderer>::New()),
      lines_(vtkSmartPointer<vtkPolyData>::New()),
      faces_(vtkSmartPointer<vtkPolyData>::New()),
      lines_actor_(vtkSmartPointer<vtkActor>::New()),
      faces_actor_(vtkSmartPointer<vtkActor>::New()) {
  setObjectName("RigView");
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(vtk_widget_);
  vtk_widget_->setRenderWindow(window_);
  window_->AddRenderer(renderer_);
  renderer_->SetBackground(0.118, 0.145, 0.204);
  for (auto [data, actor] : {std::pair{lines_, lines_actor_}, std::pair{faces_, faces_actor_}}) {
    auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
    m->SetInputData(data);
    m->SetScalarModeToUseCellData();
    actor->SetMapper(m);
    renderer_->AddActor(actor);
  }
  lines_actor_->GetProperty()->SetLineWidth(2.0);
  setMinimumSize(240, 200);
}

RigView::~RigView() = default;

void RigView::set_rig(const CameraModel& event, const CameraModel& rgb,
                      const RigidTransform& rgb_from_event,
                      const std::vector<RigidTransform>& event_from_board, double board_w,
                      double board_h, double board_x0, double board_y0) {
  event_ = event;
  rgb_ = rgb;
  rgb_from_event_ = rgb_from_event;
  poses_ = event_from_board;
  board_w_ = board_w, board_h_ = board_h, board_x0_ = board_x0, board_y0_ = board_y0;
  rebuild();
}

void RigView::set_pattern_centric(bool on) {
  pattern_centric_ = on;
  rebuild();
}

void RigView::rebuild() {
  Builder b;
  frustums_ = boards_ = 0;
  const std::array<Eigen::Vector3d, 4> board = {
      Eigen::Vector3d(board_x0_, board_y0_, 0), Eigen::Vector3d(board_x0_ + board_w_, board_y0_, 0),
      Eigen::Vector3d(board_x0_ + board_w_, board_y0_ + board_h_, 0),
      Eigen::Vector3d(board_x0_, board_y0_ + board_h_, 0)};
  double depth = 0;
  for (const auto& p : poses_) depth += p.translation.norm();
  depth = poses_.empty() ? 1.0 : 0.25 * depth / static_cast<double>(poses_.size());
  const RigidTransform event_from_rgb = rgb_from_event_.inverse();
  const QColor ev_colour(110, 200, 255), rgb_colour(255, 190, 90);
  if (event_.width() > 0 && !pattern_centric_) {
    b.frustum(event_, RigidTransform(), depth, ev_colour);
    b.frustum(rgb_, event_from_rgb, depth, rgb_colour);
    frustums_ = 2;
    for (size_t i = 0; i < poses_.size(); ++i) {
      std::array<Eigen::Vector3d, 4> q;
      for (int k = 0; k < 4; ++k) q[k] = poses_[i].apply(board[k]);
      b.quad(q, PoseColor(static_cast<int>(i)), 110);
      ++boards_;
    }
  } else if (event_.width() > 0) {
    b.quad(board, QColor(230, 230, 230), 140);
    boards_ = 1;
    for (size_t i = 0; i < poses_.size(); ++i) {
      const RigidTransform board_from_event = poses_[i].inverse();
      const QColor c = PoseColor(static_cast<int>(i));
      b.frustum(event_, board_from_event, depth, c);
      b.frustum(rgb_, board_from_event * event_from_rgb, depth, c.darker(130));
      frustums_ += 2;
    }
  }
  lines_->SetPoints(b.lp);
  lines_->SetLines(b.lines);
  lines_->GetCellData()->SetScalars(b.lc);
  faces_->SetPoints(b.fp);
  faces_->SetPolys(b.polys);
  faces_->GetCellData()->SetScalars(b.fc);
  lines_->Modified();
  faces_->Modified();
  // Camera frame: x right, y down, z forward. Both views look from behind and above
  // the cameras (the board's frame has its z away from them too), fitted to the scene.
  double bounds[6];
  lines_->GetBounds(bounds);
  if (lines_->GetNumberOfPoints() > 0) {
    const double c[3] = {(bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2,
                         (bounds[4] + bounds[5]) / 2};
    vtkCamera* cam = renderer_->GetActiveCamera();
    cam->SetFocalPoint(c);
    cam->SetPosition(c[0] + 0.35, c[1] - 0.6, c[2] - 1.0);
    cam->SetViewUp(0, -1, 0);
    renderer_->ResetCamera();
    cam->Zoom(1.5);  // ResetCamera leaves room for a sphere around the scene
  }
  window_->Render();
}

void RigView::render() { window_->Render(); }

}  // namespace saccade::widgets
