// The File > Open Recent list, kept in QSettings (most recent first, at most 10).
#pragma once

#include <QObject>
#include <QStringList>

class QMenu;

namespace saccade::app {

class RecentFiles : public QObject {
  Q_OBJECT
 public:
  // Fills `menu` now and whenever the list changes.
  RecentFiles(QMenu* menu, QObject* parent = nullptr);
  void add(const QString& path);
  QStringList paths() const;

 signals:
  void open_requested(const QString& path);

 private:
  void rebuild();
  QMenu* menu_;
};

}  // namespace saccade::app
