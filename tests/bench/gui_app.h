// The QApplication of the workstation benchmarks, offscreen unless
// QT_QPA_PLATFORM says otherwise (created on first use, kept for the run).
#pragma once

#include <QApplication>

namespace saccade::bench {

inline QApplication& App() {
  static int argc = 1;
  static char name[] = "saccade-bench";
  static char* argv[] = {name, nullptr};
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  static QApplication app(argc, argv);
  return app;
}

}  // namespace saccade::bench
