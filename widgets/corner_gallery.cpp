#include "widgets/corner_gallery.h"

#include <QPainter>
#include <algorithm>

namespace saccade::widgets {

namespace {
constexpr int kThumbHeight = 120;
}

CornerGallery::CornerGallery(QWidget* parent) : QListWidget(parent) {
  setObjectName("CornerGallery");
  setViewMode(QListView::IconMode);
  setResizeMode(QListView::Adjust);
  setMovement(QListView::Static);
  setSpacing(6);
  setWordWrap(true);
  setIconSize(QSize(2 * kThumbHeight * 4 / 3 + 4, kThumbHeight));
  setSelectionMode(QAbstractItemView::ExtendedSelection);
  connect(this, &QListWidget::itemChanged, this,
          [this](QListWidgetItem*) { emit inclusion_changed(); });
  connect(this, &QListWidget::itemDoubleClicked, this,
          [this](QListWidgetItem* it) { emit pose_activated(row(it)); });
}

QImage CornerGallery::Compose(const QImage& event, const QImage& rgb, int height) {
  const QImage a =
      event.isNull() ? QImage() : event.scaledToHeight(height, Qt::SmoothTransformation);
  const QImage b = rgb.isNull() ? QImage() : rgb.scaledToHeight(height, Qt::SmoothTransformation);
  const int wa = a.isNull() ? height * 4 / 3 : a.width(),
            wb = b.isNull() ? height * 4 / 3 : b.width();
  QImage out(wa + wb + 4, height, QImage::Format_RGB32);
  out.fill(QColor(40, 44, 52));
  QPainter p(&out);
  if (!a.isNull()) p.drawImage(0, 0, a);
  if (!b.isNull()) p.drawImage(wa + 4, 0, b);
  p.setPen(QColor(200, 200, 200));
  if (a.isNull()) p.drawText(QRect(0, 0, wa, height), Qt::AlignCenter, "no event view");
  if (b.isNull()) p.drawText(QRect(wa + 4, 0, wb, height), Qt::AlignCenter, "no RGB frame");
  return out;
}

void CornerGallery::set_entries(const std::vector<Entry>& entries) {
  QSignalBlocker block(this);
  clear();
  for (const Entry& e : entries) {
    auto* it = new QListWidgetItem(QIcon(QPixmap::fromImage(Compose(e.event, e.rgb, kThumbHeight))),
                                   e.name + "\n" + e.status, this);
    it->setData(Qt::UserRole, e.usable);
    it->setData(Qt::UserRole + 1, Compose(e.event, e.rgb, kThumbHeight));
    if (e.usable) {
      it->setFlags(it->flags() | Qt::ItemIsUserCheckable);
      it->setCheckState(e.included ? Qt::Checked : Qt::Unchecked);
    } else {
      it->setFlags(it->flags() & ~Qt::ItemIsUserCheckable);
      it->setForeground(QColor(200, 90, 80));
    }
    it->setToolTip(e.usable ? "Uncheck to leave this pose out of the calibration"
                            : "Not usable: " + e.status);
  }
  block.unblock();
  emit inclusion_changed();
}

bool CornerGallery::included(int index) const {
  const QListWidgetItem* it = item(index);
  return it && it->data(Qt::UserRole).toBool() && it->checkState() == Qt::Checked;
}

void CornerGallery::set_included(int index, bool on) {
  if (QListWidgetItem* it = item(index); it && it->data(Qt::UserRole).toBool())
    it->setCheckState(on ? Qt::Checked : Qt::Unchecked);
}

std::vector<int> CornerGallery::included_poses() const {
  std::vector<int> out;
  for (int i = 0; i < count(); ++i)
    if (included(i)) out.push_back(i);
  return out;
}

QImage CornerGallery::thumbnail(int index) const {
  const QListWidgetItem* it = item(index);
  return it ? it->data(Qt::UserRole + 1).value<QImage>() : QImage();
}

}  // namespace saccade::widgets
