#include "app/gui/theme.h"

#include <QApplication>
#include <QFile>

// Outside any namespace, as Qt's macro requires: the resources live in a static library.
static void InitResources() { Q_INIT_RESOURCE(saccade); }

namespace saccade::app {

bool ApplyAppTheme(QApplication* app) {
  InitResources();
  QFile theme(":/saccade/themes/dark.qss");
  if (!theme.open(QIODevice::ReadOnly)) return false;
  app->setStyleSheet(QString::fromUtf8(theme.readAll()));
  return true;
}

}  // namespace saccade::app
