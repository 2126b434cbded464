// Opening a sequence in a workstation window the way the GUI tests need it.
#pragma once

#include <QSignalSpy>
#include <QSize>
#include <QString>

#include "app/gui/main_window.h"

namespace saccade::app {

// Opens `path` in `w` (empty: the built-in forward-collision demo), shown at
// `size` and not interactive, and waits for it (false on failure).
inline bool OpenShown(MainWindow& w, QSize size, const QString& path, int timeout_ms = 60000) {
  w.set_interactive(false);
  w.resize(size);
  w.show();
  QSignalSpy ready(&w, &MainWindow::ready);
  if (path.isEmpty()) w.open_demo("forward-collision");
  else w.open_path(path);
  return ready.wait(timeout_ms) && ready[0][0].toBool();
}

}  // namespace saccade::app
