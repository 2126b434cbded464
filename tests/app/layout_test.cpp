// What a new user sees first: forms that fit their docks at every window size,
// axes that read cleanly, the central area given to the streams there are, and
// one time base in every read-out (tests/app/screenshot_e2e_test.cpp looks at the
// pixels of the same windows).
#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDockWidget>
#include <QLabel>
#include <QPushButton>
#include <QTextDocument>
#include <QScrollArea>
#include <QSignalSpy>
#include <QStackedWidget>

#include "app/gui/main_window.h"
#include "app/gui/sequence_views.h"
#include "app/gui/timeline_controller.h"
#include "tests/app/open_window.h"
#include "tests/support/test_data.h"
#include "widgets/image_view.h"
#include "widgets/plot_panel.h"
#include "widgets/space_time_view.h"
#include "widgets/timeline_widget.h"

namespace saccade::app {
namespace {


QString Evt3Sample() { return QString::fromStdString(test::RealData("evt3_sample.raw")); }

// Every button, check box, combo box and label of the dock shows its whole text
// and lies inside the dock's visible area.
void ExpectNothingClipped(MainWindow& w, const char* dock, QSize size) {
  QDockWidget* d = w.dock(dock);
  ASSERT_NE(d, nullptr);
  auto* scroll = qobject_cast<QScrollArea*>(d->widget());
  ASSERT_NE(scroll, nullptr) << dock;
  QWidget* viewport = scroll->viewport();
  for (QWidget* c : scroll->widget()->findChildren<QWidget*>()) {
    if (!c->isVisibleTo(scroll->widget())) continue;
    const bool text = qobject_cast<QAbstractButton*>(c) || qobject_cast<QComboBox*>(c) ||
                      (qobject_cast<QLabel*>(c) && !qobject_cast<QLabel*>(c)->wordWrap() &&
                       !qobject_cast<QLabel*>(c)->text().isEmpty());
    if (!text) continue;
    const QString what = QString("%1 '%2' in %3 at %4x%5")
                             .arg(c->metaObject()->className(),
                                  qobject_cast<QAbstractButton*>(c) ? qobject_cast<QAbstractButton*>(c)->text()
                                  : qobject_cast<QLabel*>(c)        ? qobject_cast<QLabel*>(c)->text()
                                                                    : qobject_cast<QComboBox*>(c)->currentText(),
                                  dock)
                             .arg(size.width())
                             .arg(size.height());
    // Its text at the font's width, with the frame and (combo boxes) the arrow.
    QString shown;
    int extra = 0;
    if (auto* b = qobject_cast<QAbstractButton*>(c)) shown = b->text(), extra = qobject_cast<QPushButton*>(c) ? 8 : 20;
    else if (auto* l = qobject_cast<QLabel*>(c)) shown = l->text();
    else if (auto* cb = qobject_cast<QComboBox*>(c)) shown = cb->currentText(), extra = 24;
    shown.remove('&');
    if (qobject_cast<QLabel*>(c) && Qt::mightBeRichText(shown)) {
      EXPECT_GE(c->width(), c->minimumSizeHint().width()) << what.toStdString();
    } else {
      EXPECT_GE(c->width(), c->fontMetrics().horizontalAdvance(shown) + extra) << what.toStdString();
    }
    const QPoint right = c->mapTo(viewport, QPoint(c->width(), 0));
    EXPECT_LE(right.x(), viewport->width()) << what.toStdString();
  }
}

TEST(LayoutTest, FormsFitTheirDocksAtEverySize) {
  for (const QSize size : {QSize(1280, 800), QSize(1600, 1000), QSize(1920, 1080)}) {
    MainWindow w;
    ASSERT_TRUE(OpenShown(w, size, QString()));
    QApplication::processEvents();
    EXPECT_EQ(w.width(), size.width()) << "the docks' minimum widths made the window wider";
    ExpectNothingClipped(w, "PipelinesDock", size);
    w.set_mode(Mode::kAnnotate);
    QApplication::processEvents();
    ExpectNothingClipped(w, "AnnotationsDock", size);
  }
}

TEST(LayoutTest, RatesStartAtZeroAndTheYAxisOfTheCloudDoesNotOverprint) {
  MainWindow w;
  ASSERT_TRUE(OpenShown(w, QSize(1280, 800), Evt3Sample()));
  widgets::PlotPanel* plots = w.plots();
  const int rate = plots->find_plot("Event rate");
  ASSERT_GE(rate, 0);
  EXPECT_EQ(plots->y_range(rate).first, 0.0);
  EXPECT_GT(plots->y_range(rate).second, 0.0);
  EXPECT_EQ(w.space_time_view()->y_axis_label_count(), 2);
}

TEST(LayoutTest, WithoutRgbFramesTheEventViewTakesTheCentre) {
  MainWindow w;
  ASSERT_TRUE(OpenShown(w, QSize(1280, 800), Evt3Sample()));
  QApplication::processEvents();
  auto* frames = w.findChild<QWidget*>("FrameView")->parentWidget();
  auto* events = w.findChild<QWidget*>("EventImage")->parentWidget();
  EXPECT_FALSE(frames->isVisible());
  EXPECT_GT(events->width(), w.centralWidget()->width() * 9 / 10);
  // With frames (the demo) both are shown again.
  MainWindow d;
  ASSERT_TRUE(OpenShown(d, QSize(1280, 800), QString()));
  EXPECT_TRUE(d.findChild<QWidget*>("FrameImage")->isVisible());
}

TEST(LayoutTest, OneTimeBaseInEveryReadOut) {
  MainWindow w;
  ASSERT_TRUE(OpenShown(w, QSize(1280, 800), Evt3Sample()));
  // The sample's clock starts at 11.74 s.
  const qint64 begin = w.timeline()->range().begin_us;
  ASSERT_GT(begin, 11000000);
  w.timeline()->seek(begin + 21300);
  QApplication::processEvents();
  auto* timeline = w.findChild<widgets::TimelineWidget*>();
  ASSERT_NE(timeline, nullptr);
  EXPECT_EQ(timeline->time_origin(), begin);
  EXPECT_EQ(w.plots()->time_origin(), begin);
  const QString caption = w.findChild<widgets::ImageView*>("EventImage")->caption();
  EXPECT_TRUE(caption.contains("t = 0.021 s")) << caption.toStdString();
  const QString status = w.findChild<QLabel*>("TimelineTime")->text();
  EXPECT_TRUE(status.startsWith("t = 0.0213 s")) << status.toStdString();
  EXPECT_TRUE(status.contains("sensor clock 11.7")) << status.toStdString();
  // View > Sensor's absolute clock: every read-out on the sensor's clock.
  QAction* absolute = w.findChild<QAction*>("time-absolute");
  ASSERT_NE(absolute, nullptr);
  absolute->setChecked(true);
  QApplication::processEvents();
  EXPECT_EQ(timeline->time_origin(), 0);
  EXPECT_EQ(w.plots()->time_origin(), 0);
  const QString abs_caption = w.findChild<widgets::ImageView*>("EventImage")->caption();
  EXPECT_TRUE(abs_caption.contains("t = 11.7")) << abs_caption.toStdString();
  EXPECT_TRUE(w.findChild<QLabel*>("TimelineTime")->text().startsWith("t = 11.7"));
}

}  // namespace
}  // namespace saccade::app
