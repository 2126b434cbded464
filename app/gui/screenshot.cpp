#include "app/gui/screenshot.h"

#include <QApplication>
#include <QDir>
#include <QFileInfo>
#include <QWidget>

namespace saccade::app {

QImage GrabWidget(QWidget* widget) {
  QApplication::processEvents();
  return widget->grab().toImage();
}

bool SaveScreenshot(QWidget* widget, const QString& path, QString* error) {
  const QImage img = GrabWidget(widget);
  if (img.isNull()) {
    *error = "the window could not be grabbed";
    return false;
  }
  const QFileInfo fi(path);
  if (!QDir().mkpath(fi.absolutePath())) {
    *error = "cannot create folder " + fi.absolutePath();
    return false;
  }
  if (!img.save(path, "PNG")) {
    *error = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace saccade::app
