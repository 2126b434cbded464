#include "app/gui/source_watcher.h"

#include <sys/stat.h>

#include <QFileInfo>

namespace saccade::app {

SourceWatcher::SourceWatcher(QObject* parent) : QObject(parent) {
  connect(&watcher_, &QFileSystemWatcher::fileChanged, this, &SourceWatcher::check);
}

SourceWatcher::Stamp SourceWatcher::StampOf(const QString& path) {
  struct stat st {};
  Stamp s;
  if (::stat(path.toLocal8Bit().constData(), &st) != 0) return s;  // gone: size -1
  s.size = st.st_size;
  s.mtime_ns = static_cast<qint64>(st.st_mtim.tv_sec) * 1'000'000'000LL + st.st_mtim.tv_nsec;
  return s;
}

void SourceWatcher::watch(const QStringList& paths) {
  if (!watcher_.files().isEmpty()) watcher_.removePaths(watcher_.files());
  stamps_.clear();
  reported_.clear();
  for (const QString& p : paths) {
    const QString abs = QFileInfo(p).absoluteFilePath();
    if (abs.isEmpty() || stamps_.contains(abs) || !QFileInfo(abs).isFile()) continue;
    stamps_.insert(abs, StampOf(abs));
    watcher_.addPath(abs);
  }
}

void SourceWatcher::accept(const QString& path) {
  const QString abs = QFileInfo(path).absoluteFilePath();
  if (!stamps_.contains(abs)) return;
  stamps_[abs] = StampOf(abs);
  reported_.remove(abs);
  if (!watcher_.files().contains(abs) && QFileInfo(abs).isFile()) watcher_.addPath(abs);
}

void SourceWatcher::check(const QString& path) {
  if (!stamps_.contains(path)) return;
  // A file replaced by rename is no longer watched: watch the new one.
  if (!watcher_.files().contains(path) && QFileInfo(path).isFile()) watcher_.addPath(path);
  if (reported_.contains(path) || StampOf(path) == stamps_.value(path)) return;
  reported_.insert(path);
  emit source_changed(path);
}

}  // namespace saccade::app
