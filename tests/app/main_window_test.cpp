#include "app/gui/main_window.h"

#include <gtest/gtest.h>

#include <QApplication>
#include <QDockWidget>
#include <QTest>

#include "app/gui/screenshot.h"
#include "tests/app/image_checks.h"
#include "widgets/space_time_view.h"

namespace saccade::app {
namespace {

TEST(MainWindowTest, HasTheDesignDocksAndModes) {
  MainWindow w;
  for (const char* name : {"TimelineDock", "PlotsDock", "SpaceTimeDock", "PipelinesDock", "LogDock"})
    EXPECT_NE(w.dock(name), nullptr) << name;
  EXPECT_EQ(w.mode(), Mode::kInspect);
  w.set_mode(Mode::kAnnotate);
  EXPECT_EQ(w.mode(), Mode::kAnnotate);
}

TEST(MainWindowTest, RendersANonBlankWindowWithThe3DView) {
  MainWindow w;
  w.resize(1400, 900);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  QTest::qWait(200);
  const QImage img = GrabWidget(&w);
  ASSERT_FALSE(img.isNull());
  EXPECT_EQ(img.size(), QSize(1400, 900));
  EXPECT_GT(test::DistinctColours(img), 50) << "window looks blank";

  // The VTK view must have drawn its axes: light grey lines and labels over the dark gradient.
  widgets::SpaceTimeView* view = w.space_time_view();
  const QImage vtk = GrabWidget(view);
  ASSERT_FALSE(vtk.isNull());
  ASSERT_GT(vtk.width(), 100);
  EXPECT_GT(test::DistinctColours(vtk), 20) << "3-D view did not render";
  const double light = test::FractionNear(vtk, QColor(180, 190, 210), 60);
  EXPECT_GT(light, 0.002) << "no axis lines or labels in the 3-D view";
  // Mostly the background: axes are lines, not fills.
  EXPECT_LT(light, 0.5);
}

}  // namespace
}  // namespace saccade::app
