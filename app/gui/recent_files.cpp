#include "app/gui/recent_files.h"

#include <QFileInfo>
#include <QMenu>
#include <QSettings>

namespace saccade::app {

namespace {
constexpr int kMax = 10;
const char* kKey = "recent_files";
}  // namespace

RecentFiles::RecentFiles(QMenu* menu, QObject* parent) : QObject(parent), menu_(menu) { rebuild(); }

QStringList RecentFiles::paths() const { return QSettings().value(kKey).toStringList(); }

void RecentFiles::add(const QString& path) {
  QStringList list = paths();
  const QString abs = QFileInfo(path).absoluteFilePath();
  list.removeAll(abs);
  list.prepend(abs);
  while (list.size() > kMax) list.removeLast();
  QSettings().setValue(kKey, list);
  rebuild();
}

void RecentFiles::rebuild() {
  menu_->clear();
  const QStringList list = paths();
  for (int i = 0; i < list.size(); ++i) {
    const QString p = list[i];
    QAction* a = menu_->addAction(QString("&%1 %2").arg(i + 1).arg(QFileInfo(p).fileName()));
    a->setToolTip(p);
    a->setStatusTip(p);
    connect(a, &QAction::triggered, this, [this, p] { emit open_requested(p); });
  }
  if (list.isEmpty()) menu_->addAction("(none yet)")->setEnabled(false);
  menu_->addSeparator();
  menu_->addAction("Clear the list", this, [this] {
    QSettings().remove(kKey);
    rebuild();
  });
}

}  // namespace saccade::app
