// SourceWatcher: notices when a file the workstation shows changes on disk (the
// recording rewritten by another program, the session or its rig edited), by
// size and modification time. Editors that save by replacing the file are
// followed: the new file is watched again.
#pragma once

#include <QFileSystemWatcher>
#include <QHash>
#include <QObject>
#include <QSet>
#include <QStringList>

namespace saccade::app {

class SourceWatcher : public QObject {
  Q_OBJECT
 public:
  explicit SourceWatcher(QObject* parent = nullptr);

  // Watches these files (folders and missing paths are skipped), forgetting the
  // previous set; what they are now is the reference.
  void watch(const QStringList& paths);
  // `path` was just written by the workstation itself (the session on save): what
  // it is now becomes the reference, so that the write is not reported.
  void accept(const QString& path);
  // Files that differ from the reference (each reported once until watch()).
  QStringList changed() const { return reported_.values(); }

 signals:
  void source_changed(const QString& path);

 private:
  struct Stamp {
    qint64 size = -1;
    qint64 mtime_ns = 0;
    bool operator==(const Stamp& o) const { return size == o.size && mtime_ns == o.mtime_ns; }
  };
  static Stamp StampOf(const QString& path);
  void check(const QString& path);

  QFileSystemWatcher watcher_;
  QHash<QString, Stamp> stamps_;
  QSet<QString> reported_;
};

}  // namespace saccade::app
