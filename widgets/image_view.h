// ImageView: an image scaled to fit with its aspect ratio kept, with labelled
// boxes drawn over it in image coordinates. Used for the event and RGB views.
// The wheel zooms about the cursor (up to 64x, pixels drawn as squares), a drag
// with the middle or right button pans; a region of interest can be shown, the
// rest of the image dimmed.
#pragma once

#include <QColor>
#include <QImage>
#include <QRectF>
#include <QString>
#include <QWidget>
#include <utility>
#include <vector>

namespace saccade::widgets {

struct OverlayBox {
  QRectF rect;   // image pixels
  QString label;
  int track_id = -1;
  QColor color = QColor();  // valid: this colour and no "#id" (e.g. detections); else the track's
  bool dashed = false;      // interpolated, derived or being drawn
  bool selected = false;    // drawn thicker, with resize handles
};

// A point marker (e.g. a focus of expansion): a cross in a circle with a label.
struct OverlayMarker {
  QPointF pos;  // image pixels
  QString label;
  QColor color;
};

// A polyline in image pixels (a track's trail), optionally ending in an arrow
// head (a velocity).
struct OverlayPath {
  std::vector<QPointF> points;
  QColor color;
  bool arrow = false;
  QString label;  // drawn at the last point
};

class ImageView : public QWidget {
  Q_OBJECT
 public:
  explicit ImageView(QWidget* parent = nullptr);
  void set_image(const QImage& image);
  void set_boxes(std::vector<OverlayBox> boxes);
  void set_caption(const QString& caption);
  void set_markers(std::vector<OverlayMarker> markers);
  void set_paths(std::vector<OverlayPath> paths);
  const std::vector<OverlayPath>& paths() const { return paths_; }
  // Small captioned images stacked in the top-right corner (e.g. an IWE before and after warping).
  void set_insets(std::vector<std::pair<QString, QImage>> insets);
  size_t marker_count() const { return markers_.size(); }
  size_t inset_count() const { return insets_.size(); }
  const QImage& image() const { return image_; }
  const QString& caption() const { return caption_; }
  // Labels and caption this much larger (demo mode's legible fonts); 1 by default.
  void set_text_scale(double scale);
  // Where image pixel (x, y) lands in the widget, and back (continuous image
  // coordinates: pixel centres at x + 0.5).
  QPointF to_widget(const QPointF& image_px) const;
  QPointF to_image(const QPointF& widget_px) const;
  // Image pixels per widget pixel (for hit tolerances).
  double image_per_widget() const;
  // Zoom (1: the whole image fits) about image point `centre`, which lands at the
  // middle of the view; clamped to [1, 64] and to the image.
  void set_zoom(double zoom, QPointF centre);
  // Zooms by `factor` keeping the image point under widget position `anchor` in place.
  void zoom_at(QPointF anchor, double factor);
  void reset_zoom();
  double zoom() const { return zoom_; }
  QPointF zoom_centre() const { return centre_; }
  // A region of interest (image pixels), outlined with the outside dimmed; empty: none.
  void set_roi(const QRectF& roi);
  const QRectF& roi() const { return roi_; }
  // A rectangle being dragged out (dashed, no label); empty: none.
  void set_rubber_band(const QRectF& r);
  // What the overlays' colours mean, as swatches in the bottom-left corner; empty: none.
  void set_legend(std::vector<std::pair<QColor, QString>> entries);
  const std::vector<std::pair<QColor, QString>>& legend() const { return legend_; }
  const std::vector<OverlayBox>& boxes() const { return boxes_; }

 signals:
  // Mouse input in continuous image coordinates (for the annotation tools; moves
  // also without a button, for the pixel read-out).
  void mouse_pressed(QPointF image_pos, Qt::MouseButton button, Qt::KeyboardModifiers mods);
  void mouse_moved(QPointF image_pos, Qt::MouseButtons buttons);
  void mouse_released(QPointF image_pos, Qt::MouseButton button);
  // The image set last has been painted on screen (latency measurements).
  void painted();

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;

 private:
  QRectF fit_rect() const;     // the whole image, fitted
  QRectF target_rect() const;  // where the image is drawn, zoomed
  double zoom_ = 1.0;
  QPointF centre_{-1, -1};     // image point at the middle (negative: the image's centre)
  QPointF pan_from_;           // widget position of the pan drag (negative: none)
  bool panning_ = false;
  QRectF roi_, rubber_band_;
  std::vector<std::pair<QColor, QString>> legend_;
  QImage image_;
  std::vector<OverlayBox> boxes_;
  std::vector<OverlayMarker> markers_;
  std::vector<OverlayPath> paths_;
  std::vector<std::pair<QString, QImage>> insets_;
  QString caption_;
  double text_scale_ = 1.0;
};

// Colour of a track's overlays (stable per id).
QColor TrackColor(int track_id);

}  // namespace saccade::widgets
