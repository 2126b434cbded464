// The gtest main of GUI tests: sets VTK's surface format, creates the
// QApplication (tests run under xvfb-run), seeds RNGs.
#include <gtest/gtest.h>

#include <QApplication>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <cstdio>
#include <cstdlib>

#include "app/gui/theme.h"
#include "engine/core/log.h"
#include "tests/support/test_data.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  // The workstation's theme: widgets, dialogs and screenshots look as users see them.
  saccade::app::ApplyAppTheme(&app);
  std::srand(saccade::test::TestSeed());
  saccade::SetLogLevel(saccade::LogLevel::kWarn);
  std::printf("test seed: %u\n", saccade::test::TestSeed());
  return RUN_ALL_TESTS();
}
