// CalibrationVerify: the wizard's check of a rig on the open sequence. The RGB
// frame at the playhead with the events of the window before it drawn where the
// rig sends them (through the plane at the pattern's depth, a plane at a chosen
// depth, or the infinite homography), redrawn while scrubbing; beside it the
// transfer error measured on the pattern's corners and the parallax a plane
// transfer makes for points at other depths.
#pragma once

#include <QImage>
#include <QWidget>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "engine/detect/box_transfer.h"
#include "engine/core/rig.h"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSpinBox;

namespace saccade {
struct Sequence;
}
namespace saccade::widgets {
class ImageView;
}

namespace saccade::app {

struct CalibrationOutcome;

class CalibrationVerify : public QWidget {
  Q_OBJECT
 public:
  explicit CalibrationVerify(QWidget* parent = nullptr);
  void set_sequence(std::shared_ptr<Sequence> seq);
  // The rig to verify and what was measured with it (rig offset included).
  void set_outcome(const Rig& rig, const CalibrationOutcome& outcome);
  // A rig from elsewhere (a rig file): `measured` says what is known of its errors;
  // the parallax table is computed for a plane at plane_depth_m.
  void set_rig(const Rig& rig, double plane_depth_m, const QString& measured);
  void set_time(qint64 t_us);
  // The session's RGB frames offset as the views apply it now (View > Stream time
  // offsets); the rig being verified adds its own.
  void set_frames_offset_us(qint64 us);
  qint64 frames_offset_us() const { return frames_offset_us_; }
  // The transfer in use (after the plane choice).
  detect::BoxTransfer transfer() const;
  widgets::ImageView* view() const { return view_; }
  size_t drawn_events() const { return drawn_; }
  QString figures_text() const;

 private:
  void rebuild_map();
  void redraw();
  std::shared_ptr<Sequence> seq_;
  std::optional<Rig> rig_;
  double pattern_depth_m_ = 1.0;
  QString figures_;
  cv::Mat map_;  // event pixel -> RGB pixel (calib::TransferMap)
  qint64 t_us_ = 0;
  qint64 frames_offset_us_ = 0;
  size_t frame_index_ = SIZE_MAX;  // the frame in frame_image_
  QImage frame_image_;             // decoded, grey and dimmed
  size_t drawn_ = 0;
  QComboBox* plane_ = nullptr;
  QDoubleSpinBox* depth_ = nullptr;
  QSpinBox* window_ms_ = nullptr;
  QLabel* figures_label_ = nullptr;
  widgets::ImageView* view_ = nullptr;
};

}  // namespace saccade::app
