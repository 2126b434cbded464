#include "app/gui/screenshot.h"

#include <QApplication>
#include <QDir>
#include <QFileInfo>
#include <QWidget>
#include <QMainWindow>
#include <cstdio>

namespace saccade::app {

QImage GrabWidget(QWidget* widget) {
  QApplication::processEvents();
  return widget->grab().toImage();
}

bool SaveScreenshot(QWidget* widget, const QString& path, QString* error) {
  const QImage img = GrabWidget(widget);
  if (qEnvironmentVariableIsSet("SACCADE_DEBUG_MIN")) {
    for (QWidget* w : widget->findChildren<QWidget*>(QString(), Qt::FindDirectChildrenOnly))
      fprintf(stderr, "DEBUG %s %s min %d hint %d width %d\n", w->metaObject()->className(), w->objectName().toStdString().c_str(), w->minimumSizeHint().width(), w->minimumWidth(), w->width());
    if (auto* mw = qobject_cast<QMainWindow*>(widget)) { QWidget* c = mw->centralWidget(); for (QWidget* w : c->findChildren<QWidget*>(QString(), Qt::FindDirectChildrenOnly)) { fprintf(stderr, "DEBUGS %s %s minhint %d min %d\n", w->metaObject()->className(), w->objectName().toStdString().c_str(), w->minimumSizeHint().width(), w->minimumWidth()); for (QWidget* v : w->findChildren<QWidget*>(QString(), Qt::FindDirectChildrenOnly)) { fprintf(stderr, "DEBUGS2 %s %s minhint %d min %d\n", v->metaObject()->className(), v->objectName().toStdString().c_str(), v->minimumSizeHint().width(), v->minimumWidth()); for (QWidget* u : v->findChildren<QWidget*>(QString(), Qt::FindDirectChildrenOnly)) fprintf(stderr, "DEBUGS3 %s %s minhint %d min %d\n", u->metaObject()->className(), u->objectName().toStdString().c_str(), u->minimumSizeHint().width(), u->minimumWidth()); } } for (QWidget* w : c->findChildren<QWidget*>()) if (w->minimumSizeHint().width() > 200 || w->minimumWidth() > 200) fprintf(stderr, "DEBUGC %s %s minhint %d min %d width %d\n", w->metaObject()->className(), w->objectName().toStdString().c_str(), w->minimumSizeHint().width(), w->minimumWidth(), w->width()); }
  }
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
