// SequenceViews: draws a loaded Sequence at one time into the event view, the
// RGB view and the space-time view (event window, nearest frame, GT boxes).
#pragma once

#include <QImage>
#include <array>
#include <cmath>
#include <QPointF>
#include <QRect>
#include <QRectF>
#include <QString>
#include <optional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/motion/window_events.h"
#include "engine/repr/event_frame.h"
#include "engine/repr/noise_filter.h"
#include "widgets/image_view.h"
#include "widgets/plot_panel.h"

#include "engine/session/sequence.h"

namespace cv {
class Mat;
}

namespace saccade::widgets {
class ImageView;
class SpaceTimeView;
}  // namespace saccade::widgets

namespace saccade::app {

// An OpenCV image (8-bit or 16-bit; grey, BGR, or BGRA whose alpha is 255) as a
// QImage that shares the Mat's pixels.
QImage ToQImage(const cv::Mat& image);

// A depth image (16-bit mm or float m) coloured by distance (turbo, near red to
// far blue) up to its farthest valid pixel; 0 / non-finite (no return) black.
// `max_m` receives that distance.
cv::Mat DepthColourImage(const cv::Mat& depth, double* max_m = nullptr);

// The plots a sequence offers by itself: its event rate (per ms, ON and OFF), its
// IMU (gyroscope, accelerometer) and odometry speed, and from ground truth its
// time to collision.
// Sensor logs are shifted by `offsets` ("imu", "odometry"; absent: 0).
std::vector<std::pair<QString, std::vector<widgets::TimeSeries>>> SequencePlots(
    const Sequence& seq, const std::map<std::string, int64_t>& offsets = {});
// The sensor plots among them alone (Gyroscope, Accelerometer, Odometry speed).
std::vector<std::pair<QString, std::vector<widgets::TimeSeries>>> SensorPlots(
    const Sequence& seq, const std::map<std::string, int64_t>& offsets = {});

// The largest TTC the plots show (longer ones are drawn at it): 10 s, where a TTC
// beyond says little and would flatten the curve, unless the ground truth stays
// longer (a landing, a distant target): then its 90th percentile, rounded up to 10 s.
double TtcPlotCeiling(const Sequence& seq);

// What the TTC pipeline shows over the views for the playhead estimate.
struct TtcOverlay {
  QPointF foe_event;              // focus of expansion, event-camera pixels (NaN: none)
  QPointF foe_rgb;                // the same direction in the RGB camera (NaN: none)
  QRectF region;                  // the estimate's box region, event pixels
  QImage before, after;           // IWE without and with the estimated warp
  QString label;                  // e.g. "TTC 1.62 s"
  // The estimate's time-variant affine motion (a_x, a_y, a_z; paper 000), which
  // the IWE representation warps the event window with.
  std::optional<std::array<double, 3>> a = std::nullopt;
};

// What a detection pipeline shows over the event view: its boxes (event-camera
// pixels), their label, and the event image it saw (shown as an inset).
struct DetectionOverlay {
  std::vector<QRectF> boxes;
  QString label;
  QImage image;
  // The tracked obstacle's recent path (box centres, oldest first, with their
  // window-end times) and its image-plane velocity (px/s; NaN: none).
  std::vector<QPointF> trail = {};
  std::vector<qint64> trail_t_us = {};
  QPointF velocity_px_s{std::nan(""), std::nan("")};
  // Classified proposals on the RGB frame (labels with scores); when present they
  // replace the event boxes carried through the rig.
  std::vector<widgets::OverlayBox> rgb_classified = {};
};

class SequenceViews {
 public:
  // `space_time` may be null (no 3-D view, e.g. offscreen benchmarks).
  SequenceViews(widgets::ImageView* events, widgets::ImageView* frames, widgets::SpaceTimeView* space_time);

  void set_sequence(std::shared_ptr<Sequence> seq);
  // The captions and read-outs show seconds since this time (the timeline's
  // time base: the recording's start, or the sensor's zero).
  void set_time_origin(int64_t origin_us) { origin_us_ = origin_us; }
  int64_t time_origin() const { return origin_us_; }
  // The view of the depth stream (the frame nearest to the playhead, coloured by
  // distance); null: none.
  void set_depth_view(widgets::ImageView* depth) { depth_view_ = depth; }
  const std::shared_ptr<Sequence>& sequence() const { return seq_; }
  // Shows the event window ending at t_us (by time or by count, see
  // set_window_us / set_window_events) and the RGB frame nearest to it.
  void show(int64_t t_us);
  // The event window: its length in time, or (events > 0) the last `events`
  // events before the playhead, whatever time they span.
  void set_window_us(int64_t us);
  void set_window_events(int64_t events);
  int64_t window_us() const { return window_us_; }
  int64_t window_events() const { return window_events_; }
  // A stream's offset to the event timeline that the user set (the session's
  // offsets_us: "frames", "depth", "imu", "odometry"); a sample stamped t is shown
  // at t + offset. For the RGB frames the whole shift adds the rig's
  // rgb_time_offset_us.
  void set_stream_offset_us(const std::string& role, int64_t us);
  int64_t stream_offset_us(const std::string& role) const;
  const std::map<std::string, int64_t>& stream_offsets() const { return offsets_; }
  void set_frames_offset_us(int64_t us) { set_stream_offset_us("frames", us); }
  int64_t frames_offset_us() const { return stream_offset_us("frames"); }
  int64_t frame_shift_us() const;
  // Noise filters on the event window (background activity, refractory).
  void set_noise_filter(const repr::NoiseFilterOptions& options);
  const repr::NoiseFilterOptions& noise_filter() const { return noise_; }
  // Colours of the polarity view (Metavision's dark and light, cool-warm, grey).
  void set_palette(repr::Palette p);
  repr::Palette palette() const { return palette_; }
  // The event view's read-out at an image position: "x 12, y 40: 3 events, last at
  // t = 1.2345 s (ON)", or "" outside the sensor.
  QString event_readout(QPointF image_pos) const;
  // A region of interest of the event view (sensor pixels [x0, x1) x [y0, y1)):
  // only its events are shown and read out; nullopt: the whole sensor.
  void set_roi(std::optional<QRect> roi);
  const std::optional<QRect>& roi() const { return roi_; }
  // What is drawn over the views; each can be hidden.
  enum class Overlay { kGroundTruth, kAnnotations, kPipelines, kInsets };
  void set_overlay_visible(Overlay o, bool on);
  bool overlay_visible(Overlay o) const { return overlays_[static_cast<int>(o)]; }
  // Rebuilds the 3-D cloud of the 30 ms before t_us (heavier: callers throttle it),
  // with the ground-truth boxes of the event camera as prisms through it.
  void show_cloud(int64_t t_us);
  // The cloud's colours: by polarity or by time (no 3-D view: ignored).
  void set_cloud_color_by_time(bool by_time);
  bool cloud_color_by_time() const { return cloud_by_time_; }
  int64_t time_us() const { return t_us_; }
  void set_representation(repr::Representation r);
  // Paper 002's Most Recent Event Queue image of the window (uncompensated) instead.
  void set_mreq_representation();
  bool mreq_representation() const { return mreq_; }
  // The image of warped events: the window carried to the playhead by the TTC
  // estimate's motion (time-variant affine), unwarped while there is none.
  void set_iwe_representation();
  bool iwe_representation() const { return iwe_; }
  // Whether the IWE shown was warped by a motion model.
  bool iwe_warped() const { return iwe_warped_; }
  // Shown over the event and RGB views until cleared (nullopt).
  void set_ttc_overlay(std::optional<TtcOverlay> overlay);
  const std::optional<TtcOverlay>& ttc_overlay() const { return ttc_; }
  void set_detection_overlay(std::optional<DetectionOverlay> overlay);
  const std::optional<DetectionOverlay>& detection_overlay() const { return detection_; }
  // Annotation boxes, drawn over the rest without redrawing the images (cheap
  // enough for every mouse move of a drag).
  void set_annotation_boxes(std::vector<widgets::OverlayBox> event, std::vector<widgets::OverlayBox> rgb);
  repr::Representation representation() const { return rep_; }
  QString summary() const;

 private:
  int64_t origin_us_ = 0;
  widgets::ImageView* events_;
  widgets::ImageView* frames_;
  widgets::SpaceTimeView* space_time_;
  std::shared_ptr<Sequence> seq_;
  int64_t t_us_ = 0;
  repr::Representation rep_ = repr::Representation::kPolarity;
  bool mreq_ = false;
  bool iwe_ = false, iwe_warped_ = false;
  std::optional<motion::Undistorter> undistorter_;  // of the sequence's event camera, built on first use
  const motion::Undistorter& undistorter();
  QImage EventImage(const EventSpan& win, int64_t t, int64_t window_us);
  std::vector<widgets::OverlayPath> FlowArrows(const TtcOverlay& o);
  int64_t window_us_ = 10000;
  int64_t window_events_ = 0;
  std::map<std::string, int64_t> offsets_;  // by stream role; absent: 0
  int64_t shown_frame_ = -1;  // the RGB frame whose image the view holds (-1: none)
  widgets::ImageView* depth_view_ = nullptr;
  int64_t shown_depth_ = -1;  // likewise for the depth view
  void show_depth(int64_t t);
  repr::Palette palette_ = repr::Palette::kDark;
  EventSpan shown_;  // the event window last drawn
  // The read-out's per-pixel event count and last event (index into shown_, -1:
  // none) of the window shown, built at the first read-out after each redraw:
  // a mouse move then costs a lookup, not a scan of the window.
  mutable std::vector<uint32_t> readout_count_;
  mutable std::vector<int64_t> readout_last_;
  mutable bool readout_valid_ = false;
  repr::NoiseFilterOptions noise_;
  repr::NoiseFilter noise_filter_;  // holds shown_'s events when a noise filter is on (and no ROI)
  std::vector<Event> filtered_;     // shown_'s events when the ROI is on
  std::optional<QRect> roi_;
  bool overlays_[4] = {true, true, true, true};
  bool cloud_by_time_ = false;
  std::optional<TtcOverlay> ttc_;
  std::optional<DetectionOverlay> detection_;
  void apply_boxes();
  std::vector<widgets::OverlayBox> event_base_, rgb_base_, event_annot_, rgb_annot_;
  size_t gt_shown_ = 0, rgb_gt_shown_ = 0;  // ground-truth boxes among the base boxes
  bool flow_shown_ = false;
};

}  // namespace saccade::app
