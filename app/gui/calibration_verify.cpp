#include "app/gui/calibration_verify.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>

#include "app/gui/calibration_job.h"
#include "app/gui/sequence_views.h"
#include "calibration/diagnostics.h"
#include "engine/session/sequence.h"
#include "widgets/image_view.h"

namespace saccade::app {

CalibrationVerify::CalibrationVerify(QWidget* parent) : QWidget(parent) {
  setObjectName("CalibrationVerify");
  auto* layout = new QHBoxLayout(this);
  auto* side = new QWidget(this);
  side->setMaximumWidth(400);
  auto* form = new QFormLayout(side);
  plane_ = new QComboBox(side);
  plane_->setObjectName("VerifyPlane");
  plane_->addItems({"Plane at the pattern's depth", "Plane at a chosen depth",
                    "Infinite homography (rotation only)"});
  depth_ = new QDoubleSpinBox(side);
  depth_->setRange(0.05, 1000);
  depth_->setDecimals(2);
  depth_->setValue(1.0);
  depth_->setSuffix(" m");
  depth_->setEnabled(false);
  window_ms_ = new QSpinBox(side);
  window_ms_->setRange(1, 500);
  window_ms_->setValue(10);
  window_ms_->setSuffix(" ms");
  form->addRow("Events land on", plane_);
  form->addRow("Depth", depth_);
  form->addRow("Event window", window_ms_);
  figures_label_ =
      new QLabel("Calibrate first: the rig found is verified here on the open sequence.", side);
  figures_label_->setWordWrap(true);
  figures_label_->setTextFormat(Qt::RichText);
  form->addRow(figures_label_);
  layout->addWidget(side);
  view_ = new widgets::ImageView(this);
  view_->setObjectName("VerifyView");
  layout->addWidget(view_, 1);
  connect(plane_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    depth_->setEnabled(i == 1);
    rebuild_map();
  });
  connect(depth_, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
          [this] { rebuild_map(); });
  connect(window_ms_, qOverload<int>(&QSpinBox::valueChanged), this, [this] { redraw(); });
}

void CalibrationVerify::set_sequence(std::shared_ptr<Sequence> seq) {
  seq_ = std::move(seq);
  frame_index_ = SIZE_MAX;
  redraw();
}

void CalibrationVerify::set_outcome(const Rig& rig, const CalibrationOutcome& o) {
  const auto& t = o.result.transfer;
  set_rig(rig, o.pattern_depth_m,
          QString("Transfer of the pattern's corners, mean / RMS: <b>%1 / %2 px</b> through each "
                  "view's board plane; %3 / %4 px by paper 001's Eqs. 3-6 (depth-free, averaged "
                  "extrinsic ratios); %5 / %6 px through the infinite homography.")
              .arg(t.plane.mean_px, 0, 'f', 3)
              .arg(t.plane.rms_px, 0, 'f', 3)
              .arg(t.paper001.mean_px, 0, 'f', 2)
              .arg(t.paper001.rms_px, 0, 'f', 2)
              .arg(t.infinite_homography.mean_px, 0, 'f', 2)
              .arg(t.infinite_homography.rms_px, 0, 'f', 2));
}

void CalibrationVerify::set_rig(const Rig& rig, double plane_depth_m, const QString& measured) {
  rig_ = rig;
  pattern_depth_m_ = plane_depth_m > 0 ? plane_depth_m : 1.0;
  plane_->setItemText(
      0, QString("Plane at the pattern's depth (%1 m)").arg(pattern_depth_m_, 0, 'f', 2));
  // The parallax of each transfer for points at other depths (calib::ParallaxPx).
  detect::BoxTransfer plane, inf;
  plane.depth_m = pattern_depth_m_;
  inf.at_infinity = true;
  QString t =
      measured +
      QString(
          "<br><br>Parallax (px, worst over the image) of a point at a depth other than the "
          "plane's:<table cellspacing=4><tr><th>depth</th><th>plane %1 "
          "m</th><th>infinite</th></tr>")
          .arg(pattern_depth_m_, 0, 'f', 2);
  for (double d : {0.3, 0.5, 1.0, 2.0, 5.0, 10.0, 100.0})
    t += QString("<tr><td>%1 m</td><td>%2</td><td>%3</td></tr>")
             .arg(d)
             .arg(calib::ParallaxPx(rig, plane, d), 0, 'f', 2)
             .arg(calib::ParallaxPx(rig, inf, d), 0, 'f', 2);
  t += "</table>A homography is good enough where its parallax is below the error you can accept.";
  figures_ = t;
  figures_label_->setText(t);
  rebuild_map();
}

detect::BoxTransfer CalibrationVerify::transfer() const {
  detect::BoxTransfer t;
  t.at_infinity = plane_->currentIndex() == 2;
  t.depth_m = plane_->currentIndex() == 1 ? depth_->value() : pattern_depth_m_;
  return t;
}

QString CalibrationVerify::figures_text() const { return figures_; }

void CalibrationVerify::set_frames_offset_us(qint64 us) {
  if (us == frames_offset_us_) return;
  frames_offset_us_ = us;
  redraw();
}

void CalibrationVerify::set_time(qint64 t_us) {
  t_us_ = t_us;
  if (isVisible()) redraw();
}

void CalibrationVerify::rebuild_map() {
  map_ = rig_ ? calib::TransferMap(*rig_, transfer()) : cv::Mat();
  redraw();
}

void CalibrationVerify::redraw() {
  drawn_ = 0;
  if (!seq_ || !seq_->frames || !seq_->events || !rig_ || map_.empty()) {
    view_->set_image(QImage());
    view_->set_caption(!rig_ ? "No rig yet: calibrate first"
                             : "The open sequence has no events and RGB frames to verify on");
    return;
  }
  if (map_.cols != seq_->events->info.width || map_.rows != seq_->events->info.height) {
    view_->set_image(QImage());
    view_->set_caption(
        QString(
            "The rig's event camera is %1x%2, the open recording %3x%4: open the recording it was "
            "calibrated for")
            .arg(map_.cols)
            .arg(map_.rows)
            .arg(seq_->events->info.width)
            .arg(seq_->events->info.height));
    return;
  }
  // The RGB frame at the playhead on the event clock, with the rig being verified.
  const int64_t shift = FramesShiftUs(frames_offset_us_, &*rig_);
  const size_t k = seq_->frames->nearest(t_us_ - shift);
  if (k >= seq_->frames->size()) return;
  // The frame is decoded (and dimmed, so the events stand out) once per frame, not per scrub step.
  if (k != frame_index_) {
    auto frame = seq_->frames->read(k);
    if (!frame.ok()) {
      view_->set_caption(QString::fromStdString("RGB frame " + std::to_string(k) + ": " +
                                                frame.status().message()));
      return;
    }
    frame_image_ = ToQImage(io::Grey8(*frame)).convertToFormat(QImage::Format_RGB32);
    QPainter p(&frame_image_);
    p.fillRect(frame_image_.rect(), QColor(0, 0, 0, 110));
    frame_index_ = k;
  }
  QImage img = frame_image_.copy();
  const EventSpan win = seq_->events->events.slice(t_us_ - window_ms_->value() * 1000LL, t_us_ + 1);
  const QRgb on = qRgb(80, 200, 255), off = qRgb(255, 110, 60);
  for (const Event& e : win) {
    if (e.x >= map_.cols || e.y >= map_.rows) continue;
    const cv::Vec2f q = map_.at<cv::Vec2f>(e.y, e.x);
    if (!std::isfinite(q[0])) continue;
    const int x = static_cast<int>(std::lround(q[0])), y = static_cast<int>(std::lround(q[1]));
    if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) continue;
    reinterpret_cast<QRgb*>(img.scanLine(y))[x] = e.polarity ? on : off;
    ++drawn_;
  }
  view_->set_image(img);
  const detect::BoxTransfer t = transfer();
  view_->set_caption(
      QString("%1 events of %2 ms transferred to RGB frame %3 %4")
          .arg(drawn_)
          .arg(window_ms_->value())
          .arg(k)
          .arg(t.at_infinity ? "by the infinite homography"
                             : QString("through the plane at %1 m").arg(t.depth_m, 0, 'f', 2)));
}

}  // namespace saccade::app
