// ImageView: an image scaled to fit with its aspect ratio kept, with labelled
// boxes drawn over it in image coordinates. Used for the event and RGB views.
#pragma once

#include <QImage>
#include <QRectF>
#include <QString>
#include <QWidget>
#include <vector>

namespace saccade::widgets {

struct OverlayBox {
  QRectF rect;   // image pixels
  QString label;
  int track_id = -1;
};

class ImageView : public QWidget {
  Q_OBJECT
 public:
  explicit ImageView(QWidget* parent = nullptr);
  void set_image(const QImage& image);
  void set_boxes(std::vector<OverlayBox> boxes);
  void set_caption(const QString& caption);
  const QImage& image() const { return image_; }
  // Where image pixel (x, y) lands in the widget.
  QPointF to_widget(const QPointF& image_px) const;

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  QRectF target_rect() const;
  QImage image_;
  std::vector<OverlayBox> boxes_;
  QString caption_;
};

// Colour of a track's overlays (stable per id).
QColor TrackColor(int track_id);

}  // namespace saccade::widgets
