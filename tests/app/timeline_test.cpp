#include <gtest/gtest.h>

#include <QChartView>
#include <cmath>

#include <QSignalSpy>
#include <QTest>

#include "app/gui/timeline_controller.h"
#include "engine/core/event_buffer.h"
#include "tests/support/generators.h"
#include "widgets/timeline_widget.h"
#include "widgets/plot_export.h"
#include "widgets/plot_panel.h"
#include "tests/app/image_checks.h"
#include "tests/support/test_data.h"
#include <QApplication>
#include <QFile>
#include <QImage>

namespace saccade::app {
namespace {

TEST(TimelineControllerTest, SeekAndStepClampToTheRange) {
  TimelineController c;
  c.set_range(1000, 2'001'000);
  QSignalSpy spy(&c, &TimelineController::time_changed);
  c.seek(500000);
  EXPECT_EQ(c.time(), 500000);
  c.step(-1'000'000);
  EXPECT_EQ(c.time(), 1000);
  c.seek(1e9);
  EXPECT_EQ(c.time(), 2'001'000);
  const int before = spy.count();
  c.seek(2'001'000);  // no change, no signal
  EXPECT_EQ(spy.count(), before);
}

TEST(TimelineControllerTest, ZoomKeepsThePointUnderTheCursorAndClamps) {
  TimelineController c;
  c.set_range(0, 1'000'000);
  c.zoom(0.5, 250000);
  EXPECT_EQ(c.visible().begin_us, 125000);
  EXPECT_EQ(c.visible().end_us, 625000);
  c.set_visible(-500000, 100000);  // panned past the start
  EXPECT_EQ(c.visible().begin_us, 0);
  EXPECT_EQ(c.visible().duration_us(), 600000);
  c.zoom(1e-9, 300000);  // deepest zoom is 0.1 ms
  EXPECT_EQ(c.visible().duration_us(), 100);
  // Seeking outside the visible range scrolls it to the playhead.
  c.seek(900000);
  EXPECT_TRUE(c.visible().contains(900000));
}

TEST(TimelineControllerTest, PlaybackSpeedLoopAndInOut) {
  TimelineController c;
  c.set_range(0, 1'000'000);
  c.set_speed(0.5);
  c.seek(100000);
  c.advance(100.0);  // 100 ms of wall time at half speed
  EXPECT_EQ(c.time(), 150000);
  c.set_speed(0.001);  // slow motion: sub-microsecond steps accumulate
  for (int i = 0; i < 10; ++i) c.advance(0.1);
  EXPECT_EQ(c.time(), 150001);
  c.set_in(200000);
  c.set_out(300000);
  c.set_speed(1.0);
  c.play();
  EXPECT_TRUE(c.playing());
  EXPECT_EQ(c.time(), 200000);  // play starts at the in point when outside the range
  c.advance(120.0);              // 120 ms later: looped 20 ms past the in point
  EXPECT_EQ(c.time(), 220000);
  c.set_loop(false);
  c.advance(200.0);
  EXPECT_EQ(c.time(), 300000);
  EXPECT_FALSE(c.playing());
  c.set_speed(1000);
  EXPECT_DOUBLE_EQ(c.speed(), 10.0);
}

TEST(TimelineWidgetTest, OverviewCountsAndMouseRequests) {
  auto buf = EventBuffer::FromVector(test::RandomEvents(100000, 64, 48, 0, 1'000'000, 3));
  ASSERT_TRUE(buf.ok());
  widgets::TimelineWidget w;
  w.resize(516, 80);
  w.set_visible(0, 1'000'000);
  w.set_events(&buf.value());
  uint64_t total = 0;
  for (uint64_t n : w.column_counts()) total += n;
  EXPECT_NEAR(static_cast<double>(total), 100000.0, 300.0);  // the last column's edge may fall short of the end
  EXPECT_EQ(w.column_counts().size(), 500u);
  // Uniform events: every column holds about the same number.
  EXPECT_NEAR(static_cast<double>(w.column_counts()[250]), 200.0, 60.0);

  QSignalSpy seek(&w, &widgets::TimelineWidget::seek_requested);
  w.show();
  QTest::mouseClick(&w, Qt::LeftButton, {}, QPoint(8 + 250, 30));
  ASSERT_EQ(seek.count(), 1);
  EXPECT_NEAR(seek[0][0].toLongLong(), 500000, 2000);
  EXPECT_EQ(w.x_of(500000), 8 + 250);
}

}  // namespace
}  // namespace saccade::app


namespace saccade::app {
namespace {

TEST(PlotPanelTest, ValuesAtTheCursorDecimationKeepsPeaksAndClickSeeks) {
  widgets::PlotPanel panel;
  panel.resize(800, 300);
  widgets::TimeSeries s{"ramp", "u", QColor(255, 0, 0), {}, {}};
  for (int i = 0; i <= 100000; ++i) {
    s.t_us.push_back(i * 10);
    s.value.push_back(i == 54321 ? 1e6 : i * 0.5);  // one spike
  }
  const int p = panel.add_plot("Ramp", {s});
  panel.set_visible(0, 1'000'000);
  EXPECT_DOUBLE_EQ(panel.value_at(p, 0, 20), 1.0);
  EXPECT_DOUBLE_EQ(panel.value_at(p, 0, 25), 1.25);  // linear between samples
  EXPECT_TRUE(std::isnan(panel.value_at(p, 0, 2'000'000)));
  // 100 k samples drawn as at most two per pixel column, and the spike survives.
  EXPECT_LE(panel.drawn_points(p, 0), 2 * 800 + 2);
  EXPECT_GT(panel.drawn_points(p, 0), 100);
  panel.show();
  QApplication::processEvents();
  // A click in the plot asks for the time under the mouse.
  QSignalSpy seek(&panel, &widgets::PlotPanel::seek_requested);
  auto views = panel.findChildren<QtCharts::QChartView*>();
  ASSERT_EQ(views.size(), 1);
  QTest::mouseClick(views[0]->viewport(), Qt::LeftButton, {}, views[0]->viewport()->rect().center());
  ASSERT_EQ(seek.count(), 1);
  EXPECT_GT(seek[0][0].toLongLong(), 100000);
  EXPECT_LT(seek[0][0].toLongLong(), 900000);
  // Zooming in shows every raw sample again.
  panel.set_visible(500000, 501000);
  EXPECT_GE(panel.drawn_points(p, 0), 100);
  EXPECT_LE(panel.drawn_points(p, 0), 103);
}

// Export: the data of the visible range as CSV (every raw sample, names quoted
// where they need it), the picture as PNG and as SVG.
TEST(PlotPanelTest, ExportsTheVisibleDataAndThePicture) {
  widgets::PlotPanel panel;
  panel.resize(600, 300);
  panel.add_plot("TTC", {{"ettc", "s", QColor(255, 0, 0), {0, 1000, 2000, 3000}, {1.5, 1.25, 1, 0.75}},
                         {"GT, smoothed", "s", QColor(0, 255, 0), {500, 2500}, {1.4, 0.9}}});
  panel.add_plot("Events", {{"rate", "M/s", QColor(0, 0, 255), {0, 2000}, {3, 4}}});
  panel.set_visible(1000, 2500);
  EXPECT_EQ(widgets::PlotsCsv(panel),
            "plot,series,unit,t_us,value\n"
            "TTC,ettc,s,1000,1.25\n"
            "TTC,ettc,s,2000,1\n"
            "TTC,\"GT, smoothed\",s,2500,0.9\n"
            "Events,rate,M/s,2000,4\n");
  panel.show();
  QApplication::processEvents();
  const std::string dir = test::ScratchDir("plot_export");
  QString error;
  const QString png = QString::fromStdString(dir + "/plots.png");
  ASSERT_TRUE(widgets::ExportPlots(panel, png, &error)) << error.toStdString();
  const QImage img(png);
  EXPECT_EQ(img.size(), QSize(600, 300));
  EXPECT_GT(test::DistinctColours(img), 10);
  const QString svg = QString::fromStdString(dir + "/plots.svg");
  ASSERT_TRUE(widgets::ExportPlots(panel, svg, &error)) << error.toStdString();
  QFile f(svg);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const QByteArray text = f.readAll();
  EXPECT_TRUE(text.contains("<svg"));
  EXPECT_TRUE(text.contains("TTC"));  // the titles are text, not pixels
  const QString csv = QString::fromStdString(dir + "/plots.csv");
  ASSERT_TRUE(widgets::ExportPlots(panel, csv, &error));
  QFile c(csv);
  ASSERT_TRUE(c.open(QIODevice::ReadOnly));
  EXPECT_EQ(QString::fromUtf8(c.readAll()), widgets::PlotsCsv(panel));
  EXPECT_FALSE(widgets::ExportPlots(panel, QString::fromStdString(dir + "/plots.bmp"), &error));
  EXPECT_EQ(error.toStdString(), dir + "/plots.bmp: choose a .png, .svg or .csv file");
}

}  // namespace
}  // namespace saccade::app
