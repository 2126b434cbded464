// CornerGallery: one thumbnail per calibration pose, the event camera's view and
// the RGB frame side by side with their detected corners drawn, a status line
// under each (found in both, missing in one, moved, excluded) and a check box
// to include or exclude the pose. Double-click a pose to look at it.
#pragma once

#include <QImage>
#include <QListWidget>
#include <vector>

namespace saccade::widgets {

class CornerGallery : public QListWidget {
  Q_OBJECT
 public:
  struct Entry {
    QString name;
    QImage event, rgb;    // already drawn with their corners
    QString status;       // e.g. "both cameras", "RGB: no board"
    bool usable = false;  // the board found in both cameras
    bool included = true;
  };

  explicit CornerGallery(QWidget* parent = nullptr);
  void set_entries(const std::vector<Entry>& entries);
  size_t entry_count() const { return static_cast<size_t>(count()); }
  bool included(int index) const;
  void set_included(int index, bool on);
  // Indices of the poses to calibrate with: usable and checked.
  std::vector<int> included_poses() const;
  // The composed thumbnail of a pose (event | RGB), as shown.
  QImage thumbnail(int index) const;
  static QImage Compose(const QImage& event, const QImage& rgb, int height);

 signals:
  void inclusion_changed();
  void pose_activated(int index);
};

}  // namespace saccade::widgets
