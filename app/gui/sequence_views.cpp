#include "app/gui/sequence_views.h"

#include <QSysInfo>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "engine/core/time_range.h"
#include "engine/detect/box_transfer.h"
#include "engine/detect/obstacle.h"
#include "engine/motion/contrast.h"
#include "engine/ttc/ttc_inputs.h"
#include "app/gui/ttc_job.h"
#include "engine/repr/event_frame.h"
#include "widgets/image_view.h"
#include "widgets/space_time_view.h"

namespace saccade::app {

QImage ToQImage(const cv::Mat& bgr) {
  if (bgr.empty()) return QImage();
  cv::Mat m = bgr;
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  if (m.depth() != CV_8U) m.convertTo(m, CV_8U, m.depth() == CV_16U ? 255.0 / 65535.0 : 255.0);
  // B, G, R, A bytes are Qt's 32-bit 0xAARRGGBB words on little-endian machines.
  const bool words = m.channels() == 4 && QSysInfo::ByteOrder == QSysInfo::LittleEndian;
  if (m.channels() == 4 && !words) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  // No copy: the QImage keeps the Mat's pixels alive (a write to the QImage would detach it).
  auto* keep = new cv::Mat(m);
  return QImage(keep->data, keep->cols, keep->rows, static_cast<int>(keep->step),
                words ? QImage::Format_RGB32 : QImage::Format_BGR888, [](void* p) { delete static_cast<cv::Mat*>(p); },
                keep);
}

cv::Mat DepthColourImage(const cv::Mat& depth, double* max_m) {
  cv::Mat m;
  depth.convertTo(m, CV_32F, depth.depth() == CV_16U ? 1e-3 : 1.0);  // metres
  if (m.channels() > 1) cv::extractChannel(m, m, 0);
  const cv::Mat valid = (m > 0) & (m == m) & (m < 1e6);  // m == m: not NaN
  double hi = 0;
  cv::minMaxLoc(m, nullptr, &hi, nullptr, nullptr, valid);
  if (max_m) *max_m = hi;
  cv::Mat grey;
  // Near bright (255), far dark (1): turbo's red end is near.
  m.convertTo(grey, CV_8U, hi > 0 ? -254.0 / hi : 0.0, 255.0);
  cv::Mat out;
  cv::applyColorMap(grey, out, cv::COLORMAP_TURBO);
  out.setTo(cv::Scalar(0, 0, 0), ~valid);
  return out;
}

namespace {

// Ground-truth boxes of `camera` near t, as overlays.
std::vector<widgets::OverlayBox> BoxesAt(const std::vector<io::Box>& all, int64_t t, const std::string& camera) {
  std::vector<widgets::OverlayBox> out;
  for (const auto& b : io::BoxesNear(all, t, camera))
    out.push_back({QRectF(b.x, b.y, b.w, b.h), QString::fromStdString(b.label), static_cast<int>(b.track_id)});
  return out;
}

}  // namespace

std::vector<std::pair<QString, std::vector<widgets::TimeSeries>>> SensorPlots(
    const Sequence& seq, const std::map<std::string, int64_t>& offsets) {
  const auto offset = [&](const char* role) {
    const auto it = offsets.find(role);
    return it == offsets.end() ? int64_t{0} : it->second;
  };
  std::vector<std::pair<QString, std::vector<widgets::TimeSeries>>> plots;
  // The IMU's three axes per sensor (x red, y green, z blue) and the odometry's speed.
  const QColor axis[3] = {QColor(236, 96, 86), QColor(120, 220, 108), QColor(80, 160, 240)};
  for (const bool gyro : {true, false}) {
    if (seq.imu.empty()) break;
    std::vector<widgets::TimeSeries> series;
    for (int k = 0; k < 3; ++k) {
      widgets::TimeSeries s{QString(gyro ? "gyro " : "accel ") + "xyz"[k], gyro ? "rad/s" : "m/s^2", axis[k], {}, {}};
      s.t_us.reserve(seq.imu.size());
      s.value.reserve(seq.imu.size());
      for (const io::ImuSample& m : seq.imu) {
        s.t_us.push_back(SaturatingAdd(m.t_us, offset("imu")));
        s.value.push_back(gyro ? m.gyro_rad_s[k] : m.accel_m_s2[k]);
      }
      series.push_back(std::move(s));
    }
    plots.push_back({gyro ? "Gyroscope" : "Accelerometer", std::move(series)});
  }
  if (!seq.odometry.empty() && seq.odometry.front().has_velocity) {
    widgets::TimeSeries speed{"speed", "m/s", QColor(240, 200, 80), {}, {}};
    for (const io::OdometrySample& o : seq.odometry) {
      speed.t_us.push_back(SaturatingAdd(o.t_us, offset("odometry")));
      speed.value.push_back(o.has_velocity ? o.velocity_m_s.norm() : std::nan(""));
    }
    plots.push_back({"Odometry speed", {std::move(speed)}});
  }
  return plots;
}

std::vector<std::pair<QString, std::vector<widgets::TimeSeries>>> SequencePlots(
    const Sequence& seq, const std::map<std::string, int64_t>& offsets) {
  std::vector<std::pair<QString, std::vector<widgets::TimeSeries>>> plots;
  const EventBuffer& ev = seq.events->events;
  const MsIndexView ix = ev.index();
  if (ix.valid()) {
    widgets::TimeSeries rate{"event rate", "M events/s", QColor(64, 126, 200), {}, {}};
    for (uint64_t k = 0; k < ix.bins; ++k) {
      rate.t_us.push_back(ix.base_us + static_cast<int64_t>(k) * MsIndexView::kBinUs + MsIndexView::kBinUs / 2);
      rate.value.push_back(ev.events_in_bin(k) * 1e-3);  // events per ms -> M events per s
    }
    plots.push_back({"Event rate", {std::move(rate)}});
  }
  for (auto& plot : SensorPlots(seq, offsets)) plots.push_back(std::move(plot));
  if (!seq.gt_ttc_t_us.empty()) {
    const double ceiling = TtcPlotCeiling(seq);
    widgets::TimeSeries ttc{"TTC ground truth", "s", QColor(120, 220, 108), {}, {}};
    for (size_t i = 0; i < seq.gt_ttc_t_us.size(); ++i) {
      ttc.t_us.push_back(seq.gt_ttc_t_us[i]);
      ttc.value.push_back(std::isfinite(seq.gt_ttc_s[i]) ? std::min(seq.gt_ttc_s[i], ceiling) : std::nan(""));
    }
    plots.push_back({"Time to collision", {std::move(ttc)}});
  }
  return plots;
}

double TtcPlotCeiling(const Sequence& seq) {
  std::vector<double> finite;
  for (double v : seq.gt_ttc_s)
    if (std::isfinite(v) && v > 0) finite.push_back(v);
  if (finite.empty()) return 10.0;
  const size_t k = finite.size() * 9 / 10;
  std::nth_element(finite.begin(), finite.begin() + static_cast<ptrdiff_t>(k), finite.end());
  return std::max(10.0, std::ceil(finite[k] / 10.0) * 10.0);
}

SequenceViews::SequenceViews(widgets::ImageView* e, widgets::ImageView* f, widgets::SpaceTimeView* s)
    : events_(e), frames_(f), space_time_(s) {}

void SequenceViews::set_sequence(std::shared_ptr<Sequence> seq) {
  seq_ = std::move(seq);
  shown_frame_ = shown_depth_ = -1;
  shown_ = EventSpan();
  readout_valid_ = false;
  undistorter_.reset();
  if (!seq_) return;
  offsets_.clear();
  if (seq_->session)
    for (const auto& [role, us] : seq_->session->offsets_us)
      if (us != 0) offsets_[role] = us;
  const auto& info = seq_->events->info;
  if (roi_) {
    // A reload may bring another sensor size.
    *roi_ = roi_->intersected(QRect(0, 0, info.width, info.height));
    if (roi_->isEmpty()) roi_.reset();
    events_->set_roi(roi_ ? QRectF(*roi_) : QRectF());
  }
  if (!space_time_) return;
  space_time_->set_sensor_size(info.width, info.height);
  space_time_->reset_camera();
}

void SequenceViews::set_window_us(int64_t us) {
  window_us_ = std::max<int64_t>(1, us);
  window_events_ = 0;
  if (seq_) show(t_us_);
}

void SequenceViews::set_window_events(int64_t events) {
  window_events_ = std::max<int64_t>(0, events);
  if (seq_) show(t_us_);
}

void SequenceViews::set_stream_offset_us(const std::string& role, int64_t us) {
  us = std::clamp<int64_t>(us, -kMaxStreamOffsetUs, kMaxStreamOffsetUs);
  if (us == 0) offsets_.erase(role);
  else offsets_[role] = us;
  shown_depth_ = -1;
  if (seq_) show(t_us_);
}

int64_t SequenceViews::stream_offset_us(const std::string& role) const {
  const auto it = offsets_.find(role);
  return it == offsets_.end() ? 0 : it->second;
}

int64_t SequenceViews::frame_shift_us() const {
  return FramesShiftUs(frames_offset_us(), seq_ && seq_->rig ? &*seq_->rig : nullptr);
}

void SequenceViews::set_noise_filter(const repr::NoiseFilterOptions& options) {
  noise_ = options;
  if (seq_) show(t_us_);
}

void SequenceViews::set_palette(repr::Palette p) {
  palette_ = p;
  if (seq_) show(t_us_);
}

QString SequenceViews::event_readout(QPointF pos) const {
  if (!seq_) return QString();
  const auto& info = seq_->events->info;
  const int x = static_cast<int>(std::floor(pos.x())), y = static_cast<int>(std::floor(pos.y()));
  if (x < 0 || y < 0 || x >= info.width || y >= info.height) return QString();
  const size_t pixels = static_cast<size_t>(info.width) * static_cast<size_t>(info.height);
  if (!readout_valid_ || readout_count_.size() != pixels) {
    readout_count_.assign(pixels, 0);
    readout_last_.assign(pixels, -1);
    for (size_t i = 0; i < shown_.size(); ++i) {
      const Event& e = shown_[i];
      if (e.x >= info.width || e.y >= info.height) continue;
      const size_t p = static_cast<size_t>(e.y) * static_cast<size_t>(info.width) + e.x;
      ++readout_count_[p];
      readout_last_[p] = static_cast<int64_t>(i);
    }
    readout_valid_ = true;
  }
  const size_t p = static_cast<size_t>(y) * static_cast<size_t>(info.width) + static_cast<size_t>(x);
  const size_t n = readout_count_[p];
  const Event* last = readout_last_[p] >= 0 ? &shown_[static_cast<size_t>(readout_last_[p])] : nullptr;
  QString s = QString("x %1, y %2: %3 event%4 in the window").arg(x).arg(y).arg(n).arg(n == 1 ? "" : "s");
  if (last)
    s += QString(", last at t = %1 s (%2)").arg((last->t_us - origin_us_) * 1e-6, 0, 'f', 6).arg(last->polarity ? "ON" : "OFF");
  return s;
}

void SequenceViews::set_roi(std::optional<QRect> roi) {
  if (roi && seq_) *roi = roi->intersected(QRect(0, 0, seq_->events->info.width, seq_->events->info.height));
  if (roi && roi->isEmpty()) roi.reset();
  roi_ = roi;
  events_->set_roi(roi_ ? QRectF(*roi_) : QRectF());
  if (seq_) show(t_us_);
}

void SequenceViews::set_overlay_visible(Overlay o, bool on) {
  overlays_[static_cast<int>(o)] = on;
  if (seq_) show(t_us_);
}

void SequenceViews::show(int64_t t) {
  if (!seq_) return;
  t_us_ = t;
  const auto& info = seq_->events->info;
  const EventSpan all = seq_->events->events.span();
  EventSpan win;
  int64_t window_us = window_us_;
  if (window_events_ > 0) {
    // The last N events before t; the representations see the time they span.
    win = all.last_before(t, static_cast<size_t>(window_events_));
    window_us = win.empty() ? 1 : std::max<int64_t>(1, t - win.front().t_us);
  } else {
    win = all.slice(t - window_us, t);
  }
  size_t unfiltered = win.size();
  if (noise_.any() && !win.empty()) {
    // The correlation time before the window gives its first events their support.
    const int64_t from = win.front().t_us;
    const std::vector<Event>& kept =
        noise_filter_.run(all.slice(from - noise_.correlation_us, t), from, info.width, info.height, noise_);
    win = EventSpan(kept.data(), kept.size());
  }
  if (roi_ && !win.empty()) {
    std::vector<Event> inside;
    inside.reserve(win.size() / 4);
    const int x0 = roi_->left(), y0 = roi_->top(), x1 = x0 + roi_->width(), y1 = y0 + roi_->height();
    for (const Event& e : win)
      if (e.x >= x0 && e.x < x1 && e.y >= y0 && e.y < y1) inside.push_back(e);
    filtered_ = std::move(inside);
    win = EventSpan(filtered_.data(), filtered_.size());
  }
  events_->set_image(EventImage(win, t, window_us));
  shown_ = win;
  readout_valid_ = false;
  const bool gt = overlay_visible(Overlay::kGroundTruth), pipelines = overlay_visible(Overlay::kPipelines);
  std::vector<widgets::OverlayBox> boxes = gt ? BoxesAt(seq_->gt_boxes, t, "event") : std::vector<widgets::OverlayBox>();
  gt_shown_ = boxes.size();
  std::vector<widgets::OverlayMarker> markers, rgb_markers;
  std::vector<std::pair<QString, QImage>> insets;
  if (ttc_ && pipelines) {
    boxes.push_back({ttc_->region, "TTC region", -1, QColor(255, 200, 60)});
    if (std::isfinite(ttc_->foe_event.x())) markers.push_back({ttc_->foe_event, "FoE  " + ttc_->label, QColor(255, 200, 60)});
    if (std::isfinite(ttc_->foe_rgb.x())) rgb_markers.push_back({ttc_->foe_rgb, "FoE", QColor(255, 200, 60)});
    insets = {{"IWE, unwarped", ttc_->before}};
    if (!ttc_->after.isNull()) insets.push_back({"IWE, warped by the estimate", ttc_->after});
  }
  std::vector<widgets::OverlayPath> paths;
  if (ttc_ && ttc_->a && pipelines) paths = FlowArrows(*ttc_);
  flow_shown_ = !paths.empty();
  if (detection_ && pipelines) {
    // A colour of its own, apart from the GT tracks' and the TTC region's.
    const QColor orange(255, 96, 64);
    for (const QRectF& r : detection_->boxes) boxes.push_back({r, detection_->label, -1, orange});
    if (!detection_->image.isNull()) insets.push_back({detection_->label + " image", detection_->image});
    if (detection_->trail.size() >= 2) paths.push_back({detection_->trail, orange, false, QString()});
    const QPointF v = detection_->velocity_px_s;
    if (!detection_->trail.empty() && std::isfinite(v.x()) && std::isfinite(v.y())) {
      // The velocity as the way the box goes in the next 100 ms.
      const QPointF from = detection_->trail.back();
      paths.push_back({{from, from + v * 0.1}, QColor(255, 214, 80), true,
                       QString("%1 px/s").arg(std::hypot(v.x(), v.y()), 0, 'f', 0)});
    }
  }
  events_->set_paths(std::move(paths));
  event_base_ = std::move(boxes);
  events_->set_markers(markers);
  if (!overlay_visible(Overlay::kInsets)) insets.clear();
  events_->set_insets(insets);
  frames_->set_markers(rgb_markers);
  const QString extent = window_events_ > 0 ? QString("last %1 events: %2 ms").arg(window_events_).arg(window_us / 1000.0)
                                            : QString("%1 ms window").arg(window_us / 1000.0);
  events_->set_caption(QString("%1  t = %2 s  (%3, %4 events%5)")
                           .arg(iwe_    ? QString(iwe_warped_ ? "IWE, warped by the TTC estimate"
                                                                  : "IWE, unwarped (no motion model: estimate TTC at the playhead)")
                                : mreq_ ? QString("MREQ (K = %1)").arg(detect::ObstacleParams().queue_k)
                                        : QString(repr::RepresentationName(rep_)))
                           .arg((t - origin_us_) * 1e-6, 0, 'f', 3)
                           .arg(extent)
                           .arg(win.size())
                           .arg(noise_.any() || roi_ ? QString(" of %1%2%3")
                                                              .arg(unfiltered)
                                                              .arg(roi_ ? QString(" in the ROI %1,%2-%3,%4")
                                                                              .arg(roi_->left())
                                                                              .arg(roi_->top())
                                                                              .arg(roi_->left() + roi_->width())
                                                                              .arg(roi_->top() + roi_->height())
                                                                        : QString())
                                                              .arg(noise_.any() ? " after the noise filter" : "")
                                                        : QString()));
  rgb_gt_shown_ = 0;
  if (seq_->frames && seq_->frames->size() > 0) {
    // Frames are stamped on their own clock: shifted onto the event timeline.
    const int64_t shift = frame_shift_us();
    const size_t k = seq_->frames->nearest(t - shift);
    const int64_t frame_t = seq_->frames->timestamps()[k] + shift;
    // Decoded only when the nearest frame changes: scrubbing within one frame
    // interval (50 ms at 20 Hz) redraws the overlays, not the image.
    bool have = shown_frame_ == static_cast<int64_t>(k);
    if (!have) {
      auto img = seq_->frames->read(k);
      if (img.ok()) {
        // A frame with an alpha channel (PNG) drops it: ToQImage takes 4 channels as opaque words.
        if (img->channels() == 4) cv::cvtColor(*img, *img, cv::COLOR_BGRA2BGR);
        frames_->set_image(ToQImage(*img));
        shown_frame_ = static_cast<int64_t>(k);
        have = true;
      }
    }
    if (have) {
      std::vector<widgets::OverlayBox> rgb_boxes =
          gt ? BoxesAt(seq_->gt_boxes, frame_t, "rgb") : std::vector<widgets::OverlayBox>();
      rgb_gt_shown_ = rgb_boxes.size();
      if (detection_ && pipelines && !detection_->rgb_classified.empty()) {
        rgb_boxes.insert(rgb_boxes.end(), detection_->rgb_classified.begin(), detection_->rgb_classified.end());
      } else if (detection_ && pipelines && seq_->rig) {
        // The event boxes through the rig, on a plane 10 m away (paper 001's projection without depth).
        for (const QRectF& r : detection_->boxes)
          if (const auto b = detect::TransferBox(cv::Rect2d(r.x(), r.y(), r.width(), r.height()), *seq_->rig))
            rgb_boxes.push_back({QRectF(b->x, b->y, b->width, b->height), detection_->label, -1, QColor(255, 96, 64)});
      }
      rgb_base_ = std::move(rgb_boxes);
      frames_->set_caption(
          QString("RGB frame %1  t = %2 s%3")
              .arg(k)
              .arg((frame_t - origin_us_) * 1e-6, 0, 'f', 3)
              .arg(shift != 0 ? QString("  (offset %1 ms)").arg(shift / 1000.0) : QString()));
    }
  }
  show_depth(t);
  apply_boxes();
}

void SequenceViews::show_depth(int64_t t) {
  if (!depth_view_ || !seq_->depth || seq_->depth->size() == 0) return;
  const int64_t shift = stream_offset_us("depth");
  const size_t k = seq_->depth->nearest(t - shift);
  if (shown_depth_ == static_cast<int64_t>(k)) return;  // reset when the offset changes
  auto img = seq_->depth->read(k);
  if (!img.ok()) {
    depth_view_->set_caption(QString("Depth frame %1: %2").arg(k).arg(QString::fromStdString(img.status().message())));
    return;
  }
  double max_m = 0;
  depth_view_->set_image(ToQImage(DepthColourImage(*img, &max_m)));
  depth_view_->set_caption(QString("Depth frame %1  t = %2 s  (to %3 m)")
                               .arg(k)
                               .arg((seq_->depth->timestamps()[k] + shift - origin_us_) * 1e-6, 0, 'f', 3)
                               .arg(max_m, 0, 'f', 2));
  shown_depth_ = static_cast<int64_t>(k);
}

const motion::Undistorter& SequenceViews::undistorter() {
  if (!undistorter_) undistorter_ = ttc::EventUndistorter(*seq_);
  return *undistorter_;
}

std::vector<widgets::OverlayPath> SequenceViews::FlowArrows(const TtcOverlay& o) {
  // Paper 000's flow at t_ref, u = (a_z x - a_x, a_z y - a_y) in normalised units per
  // second, on a 5 x 5 grid over the region; scaled so that the fastest arrow spans
  // most of a grid cell (the flow's shape, not its length, is what the eye reads).
  const motion::PixelFrame& f = undistorter().frame();
  const auto& a = *o.a;
  constexpr int kGrid = 5;
  const double cell = std::min(o.region.width(), o.region.height()) / kGrid;
  std::vector<std::pair<QPointF, QPointF>> flow;  // (point, px/s)
  double fastest = 0;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j) {
      const QPointF p(o.region.left() + (i + 0.5) * o.region.width() / kGrid,
                      o.region.top() + (j + 0.5) * o.region.height() / kGrid);
      const double x = (p.x() - f.cx) / f.fx, y = (p.y() - f.cy) / f.fy;
      const QPointF v(f.fx * (a[2] * x - a[0]), f.fy * (a[2] * y - a[1]));
      fastest = std::max(fastest, std::hypot(v.x(), v.y()));
      flow.push_back({p, v});
    }
  std::vector<widgets::OverlayPath> arrows;
  if (!(fastest > 0) || !std::isfinite(fastest)) return arrows;
  const double scale = 0.8 * cell / fastest;
  for (const auto& [p, v] : flow) {
    const QPointF d = v * scale;
    if (std::hypot(d.x(), d.y()) < 2.0) continue;  // near the FoE: no direction to see
    arrows.push_back({{p, p + d}, QColor(120, 230, 255), true, QString()});
  }
  return arrows;
}

QImage SequenceViews::EventImage(const EventSpan& win, int64_t t, int64_t window_us) {
  const auto& info = seq_->events->info;
  iwe_warped_ = false;
  if (mreq_) return ToQImage(detect::MreqDisplayImage(win, info.width, info.height, detect::ObstacleParams().queue_k));
  if (!iwe_) return ToQImage(repr::DisplayImage(rep_, win, info.width, info.height, t, window_us, palette_));
  // Every event carried to the playhead, voting bilinearly into the whole sensor.
  const motion::WindowEvents w = motion::MakeWindow(win, undistorter(), t);
  const std::array<double, 3> zero = {0, 0, 0};
  const std::array<double, 3>& a = ttc_ && ttc_->a ? *ttc_->a : zero;
  iwe_warped_ = ttc_ && ttc_->a;
  if (w.size() == 0) return ToQImage(cv::Mat(info.height, info.width, CV_8UC3, cv::Scalar(0, 0, 0)));
  motion::ContrastFunction fn(w, {motion::WarpKind::kTimeVariantAffine}, {0, 0, info.width, info.height});
  return IweImage(fn.Iwe(a.data()));
}

void SequenceViews::set_annotation_boxes(std::vector<widgets::OverlayBox> event, std::vector<widgets::OverlayBox> rgb) {
  event_annot_ = std::move(event);
  rgb_annot_ = std::move(rgb);
  apply_boxes();
}

void SequenceViews::apply_boxes() {
  auto join = [](const std::vector<widgets::OverlayBox>& a, const std::vector<widgets::OverlayBox>& b) {
    std::vector<widgets::OverlayBox> out = a;
    out.insert(out.end(), b.begin(), b.end());
    return out;
  };
  const bool annotations = overlay_visible(Overlay::kAnnotations);
  events_->set_boxes(annotations ? join(event_base_, event_annot_) : event_base_);
  frames_->set_boxes(annotations ? join(rgb_base_, rgb_annot_) : rgb_base_);
  // The legend: what is drawn and in which colour.
  const bool pipelines = overlay_visible(Overlay::kPipelines);
  const auto legend = [&](size_t gt, size_t annot, bool event_view) {
    std::vector<std::pair<QColor, QString>> l;
    if (gt) l.push_back({widgets::TrackColor(1), QString("ground truth (%1, colour by track)").arg(gt)});
    if (annotations && annot) l.push_back({widgets::TrackColor(2), QString("annotations (%1)").arg(annot)});
    if (pipelines && detection_ && (!detection_->boxes.empty() || !detection_->rgb_classified.empty()))
      l.push_back({QColor(255, 96, 64), detection_->label + " detections"});
    if (pipelines && ttc_) l.push_back({QColor(255, 200, 60), "TTC region and focus of expansion"});
    if (event_view && flow_shown_) l.push_back({QColor(120, 230, 255), "TTC flow (time-variant affine)"});
    if (event_view && roi_) l.push_back({QColor(255, 214, 80), "region of interest"});
    return l;
  };
  events_->set_legend(legend(gt_shown_, event_annot_.size(), true));
  frames_->set_legend(legend(rgb_gt_shown_, rgb_annot_.size(), false));
}

void SequenceViews::set_ttc_overlay(std::optional<TtcOverlay> overlay) {
  ttc_ = std::move(overlay);
  if (seq_) show(t_us_);
}

void SequenceViews::set_detection_overlay(std::optional<DetectionOverlay> overlay) {
  detection_ = std::move(overlay);
  if (seq_) show(t_us_);
}

void SequenceViews::set_representation(repr::Representation r) {
  rep_ = r;
  mreq_ = false;
  iwe_ = false;
  if (seq_) show(t_us_);
}

void SequenceViews::set_mreq_representation() {
  mreq_ = true;
  iwe_ = false;
  if (seq_) show(t_us_);
}

void SequenceViews::set_iwe_representation() {
  iwe_ = true;
  mreq_ = false;
  if (seq_) show(t_us_);
}

void SequenceViews::show_cloud(int64_t t) {
  if (!seq_ || !space_time_) return;
  // The last 30 ms, at most 150 k events (every n-th).
  const int64_t span = 30000;
  const EventSpan cloud = seq_->events->events.slice(t - span, t);
  const size_t step = std::max<size_t>(1, cloud.size() / 150000);
  std::vector<widgets::SpaceTimeView::Point> pts;
  pts.reserve(cloud.size() / step + 1);
  for (size_t i = 0; i < cloud.size(); i += step)
    pts.push_back({static_cast<float>(cloud[i].x), static_cast<float>(cloud[i].y),
                   static_cast<float>((cloud[i].t_us - (t - span)) / 1000.0), cloud[i].polarity != 0});
  space_time_->set_time_window_ms(0, span / 1000.0);
  space_time_->set_points(pts);
  // The tracked obstacle through the cloud: its box centres inside the window.
  std::vector<widgets::SpaceTimeView::Point> track;
  if (detection_)
    for (size_t i = 0; i < detection_->trail.size() && i < detection_->trail_t_us.size(); ++i) {
      const qint64 ti = detection_->trail_t_us[i];
      if (ti < t - span || ti > t) continue;
      track.push_back({static_cast<float>(detection_->trail[i].x()), static_cast<float>(detection_->trail[i].y()),
                       static_cast<float>((ti - (t - span)) / 1000.0), true});
    }
  space_time_->set_track(track);
  // Ground-truth boxes of the event camera in the window as prisms, one pass over
  // the boxes, a sample at most every 2 ms per track.
  std::map<int64_t, std::vector<const io::Box*>> tracks;
  if (overlay_visible(Overlay::kGroundTruth))
    for (const io::Box& b : seq_->gt_boxes)
      if ((b.camera.empty() || b.camera == "event") && b.t_us >= t - span && b.t_us <= t) tracks[b.track_id].push_back(&b);
  std::vector<widgets::SpaceTimeView::Prism> list;
  for (auto& [id, boxes] : tracks) {
    std::stable_sort(boxes.begin(), boxes.end(), [](const io::Box* a, const io::Box* b) { return a->t_us < b->t_us; });
    widgets::SpaceTimeView::Prism prism{widgets::TrackColor(static_cast<int>(id)), {}};
    int64_t last = INT64_MIN;
    for (const io::Box* b : boxes) {
      if (last != INT64_MIN && b->t_us - last < 2000) continue;
      last = b->t_us;
      prism.samples.push_back({static_cast<float>((b->t_us - (t - span)) / 1000.0), QRectF(b->x, b->y, b->w, b->h)});
    }
    list.push_back(std::move(prism));
  }
  space_time_->set_prisms(list);
}

void SequenceViews::set_cloud_color_by_time(bool by_time) {
  cloud_by_time_ = by_time;
  if (space_time_)
    space_time_->set_color_mode(by_time ? widgets::SpaceTimeView::ColorMode::kTime
                                        : widgets::SpaceTimeView::ColorMode::kPolarity);
}

QString SequenceViews::summary() const {
  if (!seq_) return "No sequence loaded";
  const auto& i = seq_->events->info;
  QString s = QString("%1: %2 events, %3x%4, %5 s")
                  .arg(QString::fromStdString(seq_->session && seq_->session->scenario.contains("name")
                                                  ? seq_->session->scenario["name"].get<std::string>() + " demo"
                                                  : i.format))
                  .arg(i.event_count)
                  .arg(i.width)
                  .arg(i.height)
                  .arg((i.t_last_us - i.t_first_us) * 1e-6, 0, 'f', 2);
  if (seq_->frames) s += QString(", %1 RGB frames").arg(seq_->frames->size());
  return s;
}

}  // namespace saccade::app
