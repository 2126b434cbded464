// The QApplication of the workstation benchmarks, offscreen unless
// QT_QPA_PLATFORM says otherwise (created on first use, kept for the run and
// left to the process's end).
#pragma once

#include <QApplication>

namespace saccade::bench {

inline QApplication& App() {
  static int argc = 1;
  static char name[] = "saccade-bench";
  static char* argv[] = {name, nullptr};
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  // Never destroyed: tearing a QApplication down in the exit handlers, after the
  // workstation's OpenGL views have come and gone, crashes in Qt's post routines.
  static QApplication* app = new QApplication(argc, argv);
  return *app;
}

}  // namespace saccade::bench
