// RigView: the calibrated rig in 3-D (VTK), as MATLAB's extrinsics view shows
// it. Camera-centric: the event camera at the origin, the RGB camera where the
// calibration put it, and the board at each pose. Pattern-centric: the board at
// the origin and the rig at each pose. Poses are coloured alike in both views.
#pragma once

#include <vtkSmartPointer.h>
#include <QColor>
#include <QWidget>

#include <vector>

#include "engine/core/camera_model.h"

class QVTKOpenGLNativeWidget;
class vtkActor;
class vtkGenericOpenGLRenderWindow;
class vtkPolyData;
class vtkRenderer;

namespace saccade::widgets {

class RigView : public QWidget {
  Q_OBJECT
 public:
  explicit RigView(QWidget* parent = nullptr);
  ~RigView() override;

  // The board (its extent in its own units, origin at its first inner corner,
  // given as the corners of its outline), each pose's event_from_board, and the
  // rig's rgb_from_event. Frustums get the cameras' fields of view.
  void set_rig(const CameraModel& event, const CameraModel& rgb,
               const RigidTransform& rgb_from_event,
               const std::vector<RigidTransform>& event_from_board, double board_w, double board_h,
               double board_x0, double board_y0);
  void set_pattern_centric(bool on);
  bool pattern_centric() const { return pattern_centric_; }
  // Drawn objects: camera frustums and boards (a test checks the toggle with them).
  int frustum_count() const { return frustums_; }
  int board_count() const { return boards_; }
  static QColor PoseColor(int i);
  void render();

 private:
  void rebuild();
  QVTKOpenGLNativeWidget* vtk_widget_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkPolyData> lines_, faces_;
  vtkSmartPointer<vtkActor> lines_actor_, faces_actor_;
  CameraModel event_, rgb_;
  RigidTransform rgb_from_event_;
  std::vector<RigidTransform> poses_;
  double board_w_ = 0, board_h_ = 0, board_x0_ = 0, board_y0_ = 0;
  bool pattern_centric_ = false;
  int frustums_ = 0, boards_ = 0;
};

}  // namespace saccade::widgets
