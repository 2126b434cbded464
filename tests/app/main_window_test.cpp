#include "app/gui/main_window.h"

#include "app/gui/annotation_controller.h"
#include "app/gui/calibration_verify.h"
#include "app/gui/calibration_wizard.h"
#include "app/gui/detection_panel.h"
#include "app/gui/sequence_views.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <QApplication>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QWheelEvent>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <QAction>
#include <QMimeData>
#include <QShortcut>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTest>
#include <QUrl>

#include "app/gui/demo_controller.h"
#include "app/gui/session_controller.h"
#include "app/gui/source_watcher.h"
#include "app/gui/ttc_panel.h"
#include "app/gui/view_menu.h"
#include "engine/repr/event_frame.h"
#include "engine/session/session_file.h"
#include "app/gui/timeline_controller.h"
#include "widgets/image_view.h"
#include "widgets/plot_panel.h"
#include "widgets/timeline_widget.h"
#include "tests/app/open_window.h"
#include "tests/support/test_data.h"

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

TEST(MainWindowTest, DroppingAFileOpensItAndSetsTheTimeline) {
  MainWindow w;
  w.show();
  QSignalSpy ready(&w, &MainWindow::ready);
  QMimeData mime;
  mime.setUrls({QUrl::fromLocalFile(QString::fromStdString(test::RealData("sample_ncars.dat")))});
  // As a drag does: enter (which the window accepts), then drop.
  QDragEnterEvent enter(QPoint(100, 100), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(&w, &enter);
  EXPECT_TRUE(enter.isAccepted());
  QDropEvent drop(QPointF(100, 100), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(&w, &drop);
  ASSERT_TRUE(ready.wait(20000));
  EXPECT_TRUE(ready[0][0].toBool());
  EXPECT_EQ(w.timeline()->range().begin_us, 0);
  EXPECT_EQ(w.timeline()->range().end_us, 99952);
  // The window's shortcuts step the playhead the views show. (Xvfb has no window
  // manager to activate the window, so the shortcuts are triggered directly.)
  const auto press = [&](const QKeySequence& k) {
    for (QShortcut* s : w.findChildren<QShortcut*>())
      if (s->key() == k) emit s->activated();
  };
  const qint64 t = w.timeline()->time();
  press(QKeySequence(Qt::Key_Left));
  EXPECT_EQ(w.timeline()->time(), t - 10000);
  press(QKeySequence(Qt::Key_Home));
  EXPECT_EQ(w.timeline()->time(), 0);
  press(QKeySequence(Qt::SHIFT | Qt::Key_Right));
  EXPECT_EQ(w.timeline()->time(), 99952);  // 100 ms forward, clamped to the recording's end
  press(QKeySequence(Qt::Key_Space));
  EXPECT_TRUE(w.timeline()->playing());
  // Switching the representation redraws the event view (at a time with events).
  w.timeline()->pause();
  w.timeline()->seek(50000);
  auto* view = w.findChild<widgets::ImageView*>("EventImage");
  ASSERT_NE(view, nullptr);
  const QImage before = view->image();
  QAction* ts = w.findChild<QAction*>("rep-time-surface");
  ASSERT_NE(ts, nullptr);
  ts->trigger();
  EXPECT_NE(view->image(), before);
  // Paper 002's MREQ image: black where no event fell, a heat colour elsewhere.
  const QImage surface = view->image();
  QAction* mreq = w.findChild<QAction*>("rep-mreq");
  ASSERT_NE(mreq, nullptr);
  mreq->trigger();
  EXPECT_TRUE(w.views()->mreq_representation());
  const QImage m = view->image();
  EXPECT_NE(m, surface);
  int black = 0, lit = 0;
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) (m.pixelColor(x, y) == QColor(0, 0, 0) ? black : lit)++;
  EXPECT_GT(black, 0);
  EXPECT_GT(lit, 0);
  ts->trigger();
  EXPECT_FALSE(w.views()->mreq_representation());
}

// A session whose entries climb out of its folder: refused without a user to ask
// (as under --quit), opened when allowed (--allow-outside-paths, or "Open").
TEST(MainWindowTest, ASessionReachingOutsideItsFolderIsRefusedUnlessAllowed) {
  const std::string dir = test::ScratchDir("");
  std::filesystem::create_directories(dir + "/inner");
  std::filesystem::copy_file(test::RealData("sample_ncars.dat"), dir + "/ncars.dat",
                             std::filesystem::copy_options::overwrite_existing);
  const QString session = QString::fromStdString(dir + "/inner/s.saccade");
  std::ofstream(session.toStdString()) << R"({"saccade_session": 1, "sources": {"events": "../ncars.dat"}})";
  MainWindow w;
  w.set_interactive(false);
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(session);
  ASSERT_EQ(ready.count(), 1);  // at once, without loading anything
  EXPECT_FALSE(ready[0][0].toBool());
  EXPECT_FALSE(w.loading());
  w.set_allow_outside_paths(true);
  w.open_path(session);
  ASSERT_TRUE(ready.wait(20000));
  EXPECT_TRUE(ready[1][0].toBool());
  EXPECT_EQ(w.timeline()->range().end_us, 99952);
}

// Another program rewrites the recording while it is shown: the window says so,
// and File > Reload opens the new version.
TEST(MainWindowTest, ASourceChangedOnDiskIsNoticedAndReloaded) {
  namespace fs = std::filesystem;
  const std::string dir = test::ScratchDir("");
  const std::string rec = dir + "/rec.dat";
  fs::copy_file(test::RealData("sample_ncars.dat"), rec, fs::copy_options::overwrite_existing);
  MainWindow w;
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(QString::fromStdString(rec));
  ASSERT_TRUE(ready.wait(20000));
  ASSERT_TRUE(ready[0][0].toBool());
  QSignalSpy changed(w.source_watcher(), &SourceWatcher::source_changed);
  fs::copy_file(test::RealData("sample_ncars.dat"), rec, fs::copy_options::overwrite_existing);
  fs::last_write_time(rec, fs::last_write_time(rec) + std::chrono::seconds(2));
  ASSERT_TRUE(changed.wait(5000));
  EXPECT_EQ(changed[0][0].toString().toStdString(), rec);
  EXPECT_TRUE(w.statusBar()->currentMessage().contains("changed on disk")) << w.statusBar()->currentMessage().toStdString();
  w.reload();
  ASSERT_TRUE(ready.wait(20000));
  EXPECT_TRUE(ready[1][0].toBool());
  EXPECT_TRUE(w.source_watcher()->changed().isEmpty());  // the new version is the reference now
}

// File > Save session keeps what is open and how it is shown; opening the
// session again brings it back; autosave writes each change to the session
// without the watcher taking the write for someone else's.
TEST(MainWindowTest, SessionsSaveAndRestoreTheWorkspaceAndAutosave) {
  const std::string dir = test::ScratchDir("");
  std::filesystem::copy_file(test::RealData("sample_ncars.dat"), dir + "/ncars.dat",
                             std::filesystem::copy_options::overwrite_existing);
  const QString session = QString::fromStdString(dir + "/s.saccade");
  std::ofstream(session.toStdString()) << R"({"saccade_session": 1, "sources": {"events": "ncars.dat"}})";
  const auto open = [&](MainWindow* w, const QString& path) {
    w->set_interactive(false);
    QSignalSpy ready(w, &MainWindow::ready);
    w->open_path(path);
    return ready.wait(20000) && ready[0][0].toBool();
  };
  {
    MainWindow w;
    ASSERT_TRUE(open(&w, session));
    EXPECT_EQ(w.session()->path(), session);
    EXPECT_FALSE(w.session()->modified());
    w.timeline()->set_in(20000);
    w.timeline()->set_out(80000);
    w.timeline()->seek(55000);
    w.findChild<QAction*>("rep-count")->trigger();
    w.set_mode(Mode::kAnnotate);
    w.ttc_panel()->findChildren<QDoubleSpinBox*>().at(1)->setValue(25);  // the step, 50 -> 25 ms
    w.findChild<QAction*>("window-50000us")->trigger();
    w.findChild<QAction*>("overlay-insets")->setChecked(false);
    EXPECT_TRUE(w.session()->modified());
    const Status st = w.session()->save();
    ASSERT_TRUE(st.ok()) << st.ToString();
    EXPECT_FALSE(w.session()->modified());
    QTest::qWait(100);
    EXPECT_TRUE(w.source_watcher()->changed().isEmpty());
  }
  MainWindow w;
  ASSERT_TRUE(open(&w, session));
  EXPECT_EQ(w.timeline()->in_out(), TimeRange(20000, 80000));
  EXPECT_EQ(w.timeline()->time(), 55000);
  EXPECT_EQ(w.views()->representation(), repr::Representation::kCount);
  EXPECT_EQ(w.mode(), Mode::kAnnotate);
  EXPECT_DOUBLE_EQ(w.ttc_panel()->findChildren<QDoubleSpinBox*>().at(1)->value(), 25);
  EXPECT_EQ(w.views()->window_us(), 50000);
  EXPECT_TRUE(w.findChild<QAction*>("window-50000us")->isChecked());
  EXPECT_FALSE(w.views()->overlay_visible(SequenceViews::Overlay::kInsets));
  EXPECT_FALSE(w.findChild<QAction*>("overlay-insets")->isChecked());
  EXPECT_FALSE(w.session()->modified());

  w.set_autosave(true);
  w.session()->set_autosave_delay_ms(20);
  w.timeline()->set_out(70000);
  QTest::qWait(300);
  const auto saved = ReadSessionFile(session.toStdString());
  ASSERT_TRUE(saved.ok()) << saved.status().ToString();
  EXPECT_EQ(saved->view["in_out_us"], nlohmann::json({20000, 70000}));
  EXPECT_EQ(saved->sources.at("events"), "ncars.dat");
  EXPECT_TRUE(w.source_watcher()->changed().isEmpty());

  // Saved as elsewhere: the entries still name the recording, and Reload opens the copy.
  const QString copy = QString::fromStdString(dir + "/elsewhere/copy.saccade");
  ASSERT_TRUE(w.session()->save_as(copy).ok());
  EXPECT_EQ(w.session()->path(), copy);
  // Its entry outside the new folder needs consent like anyone's, except in this
  // workstation, which wrote it so.
  EXPECT_FALSE(ReadSessionFile(copy.toStdString()).ok());
  const auto moved = ReadSessionFile(copy.toStdString(), /*allow_outside_paths=*/true);
  ASSERT_TRUE(moved.ok()) << moved.status().ToString();
  EXPECT_EQ(moved->source("events"), dir + "/ncars.dat");
  EXPECT_EQ(moved->view["playhead_us"], 55000);
  EXPECT_TRUE(OutsideEntriesTrusted(*moved));
  QSignalSpy reopened(&w, &MainWindow::ready);
  w.reload();
  ASSERT_TRUE(reopened.wait(20000));
  EXPECT_TRUE(reopened[0][0].toBool());
  // Changed by someone else, it is not trusted any more.
  SessionFile edited = *moved;
  edited.rig = "/elsewhere/rig.json";
  EXPECT_FALSE(OutsideEntriesTrusted(edited));
}

// View > Event window by count shows the last N events whatever time they
// span; View > Overlays hides and shows the ground-truth boxes.
TEST(MainWindowTest, EventWindowByCountAndOverlayToggles) {
  const std::string dir = test::ScratchDir("");
  std::filesystem::copy_file(test::RealData("sample_ncars.dat"), dir + "/ncars.dat",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir + "/boxes.csv") << "t_us,track_id,class,x,y,w,h,score,camera\n50000,1,car,10,10,40,30,1,event\n";
  const QString session = QString::fromStdString(dir + "/boxes.saccade");
  std::ofstream(session.toStdString())
      << R"({"saccade_session": 1, "sources": {"events": "ncars.dat"}, "gt": {"boxes": "boxes.csv"}})";
  MainWindow w;
  w.set_interactive(false);
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(session);
  ASSERT_TRUE(ready.wait(20000) && ready[0][0].toBool());
  w.timeline()->seek(50000);
  auto* view = w.findChild<widgets::ImageView*>("EventImage");
  ASSERT_EQ(view->boxes().size(), 1u);
  EXPECT_TRUE(view->caption().contains("(10 ms window, ")) << view->caption().toStdString();
  ASSERT_EQ(view->legend().size(), 1u);  // what the colours mean
  EXPECT_EQ(view->legend()[0].second, "ground truth (1, colour by track)");
  w.findChild<QAction*>("overlay-gt")->setChecked(false);
  EXPECT_TRUE(view->boxes().empty());
  EXPECT_TRUE(view->legend().empty());
  w.findChild<QAction*>("overlay-gt")->setChecked(true);
  EXPECT_EQ(view->boxes().size(), 1u);
  w.findChild<QAction*>("window-10000ev")->trigger();
  EXPECT_EQ(w.views()->window_events(), 10000);
  const std::string caption = view->caption().toStdString();
  // The sample holds fewer events before 50 ms: all of them, since its start.
  EXPECT_NE(caption.find("(last 10000 events: 50 ms, 1029 events)"), std::string::npos) << caption;
  w.findChild<QAction*>("window-1000us")->trigger();
  EXPECT_EQ(w.views()->window_events(), 0);
  EXPECT_TRUE(view->caption().contains("(1 ms window, ")) << view->caption().toStdString();

  // The read-out counts the window's events at the pixel under the mouse.
  const EventSpan win = w.views()->sequence()->events->events.slice(50000 - 1000, 50000);
  ASSERT_FALSE(win.empty());
  const Event& e = win.back();
  size_t n = 0;
  for (const Event& x : win) n += x.x == e.x && x.y == e.y;
  const std::string r = w.views()->event_readout(QPointF(e.x + 0.5, e.y + 0.5)).toStdString();
  EXPECT_EQ(r.rfind(QString("x %1, y %2: %3 event").arg(e.x).arg(e.y).arg(n).toStdString(), 0), 0u) << r;
  EXPECT_NE(r.find(e.polarity ? "(ON)" : "(OFF)"), std::string::npos) << r;
  EXPECT_TRUE(w.views()->event_readout(QPointF(-1, 3)).isEmpty());
  // After a redraw it counts the new window's events.
  w.findChild<QAction*>("window-10000us")->trigger();
  size_t wide = 0;
  for (const Event& x : w.views()->sequence()->events->events.slice(50000 - 10000, 50000))
    wide += x.x == e.x && x.y == e.y;
  const std::string r10 = w.views()->event_readout(QPointF(e.x + 0.5, e.y + 0.5)).toStdString();
  EXPECT_EQ(r10.rfind(QString("x %1, y %2: %3 event").arg(e.x).arg(e.y).arg(wide).toStdString(), 0), 0u) << r10;
  w.findChild<QAction*>("window-1000us")->trigger();
  // Palettes: Metavision's light one has a white background.
  const QColor dark = view->image().pixelColor(0, 0);
  w.findChild<QAction*>("palette-light")->trigger();
  EXPECT_EQ(w.views()->palette(), repr::Palette::kLight);
  EXPECT_NE(view->image().pixelColor(0, 0), dark);
  // The background-activity filter: the caption gives what is left of the window.
  w.findChild<QAction*>("window-10000us")->trigger();
  const size_t all = w.views()->sequence()->events->events.slice(40000, 50000).size();
  w.findChild<QAction*>("noise-background-activity")->setChecked(true);
  EXPECT_TRUE(w.views()->noise_filter().background_activity);
  const std::string filtered = view->caption().toStdString();
  EXPECT_NE(filtered.find(" of " + std::to_string(all) + " after the noise filter)"), std::string::npos) << filtered;
  w.findChild<QAction*>("noise-background-activity")->setChecked(false);
  EXPECT_EQ(view->caption().toStdString().find("noise filter"), std::string::npos);
}

// The 3-D view: the ground-truth track of the event camera as a prism through the
// cloud, and the cloud coloured by time on request (kept in the session).
TEST(MainWindowTest, SpaceTimeViewShowsBoxPrismsAndColoursByTime) {
  const std::string dir = test::ScratchDir("");
  std::filesystem::copy_file(test::RealData("sample_ncars.dat"), dir + "/ncars.dat",
                             std::filesystem::copy_options::overwrite_existing);
  {
    std::ofstream boxes(dir + "/boxes.csv");
    boxes << "t_us,track_id,class,x,y,w,h,score,camera\n";
    for (int ms = 20; ms <= 50; ++ms) boxes << ms * 1000 << ",3,car," << 10 + ms / 5 << ",20,40,30,1,event\n";
  }
  const QString session = QString::fromStdString(dir + "/boxes.saccade");
  std::ofstream(session.toStdString())
      << R"({"saccade_session": 1, "sources": {"events": "ncars.dat"}, "gt": {"boxes": "boxes.csv"}})";
  MainWindow w;
  ASSERT_TRUE(OpenShown(w, QSize(1400, 900), session));
  w.timeline()->seek(50000);
  w.views()->show_cloud(50000);
  widgets::SpaceTimeView* view = w.space_time_view();
  EXPECT_EQ(view->prism_count(), 1u);
  const EventSpan cloud = w.views()->sequence()->events->events.slice(20000, 50000);
  EXPECT_EQ(view->point_count(), cloud.size());
  const QImage polarity = GrabWidget(view);
  EXPECT_GT(test::FractionNear(polarity, widgets::TrackColor(3), 30), 0.0005) << "no prism in the track's colour";
  // Hiding the ground truth removes the prism.
  w.findChild<QAction*>("overlay-gt")->setChecked(false);
  w.views()->show_cloud(50000);
  EXPECT_EQ(view->prism_count(), 0u);
  w.findChild<QAction*>("overlay-gt")->setChecked(true);
  w.views()->show_cloud(50000);
  EXPECT_EQ(view->prism_count(), 1u);

  // By time: the oldest point dark violet, the newest yellow; by polarity, white or blue.
  w.findChild<QAction*>("cloud-time")->trigger();
  EXPECT_TRUE(w.views()->cloud_color_by_time());
  EXPECT_EQ(view->point_color({0, 0, 0.0f, true}), QColor(68, 1, 84));
  EXPECT_EQ(view->point_color({0, 0, 30.0f, false}), QColor(253, 231, 37));
  EXPECT_EQ(view->point_color({0, 0, 15.0f, false}), QColor(33, 145, 140));
  const QImage by_time = GrabWidget(view);
  EXPECT_NE(by_time, polarity);
  EXPECT_GT(test::FractionNear(by_time, QColor(253, 231, 37), 40), test::FractionNear(polarity, QColor(253, 231, 37), 40));
  w.findChild<QAction*>("cloud-polarity")->trigger();
  EXPECT_EQ(view->point_color({0, 0, 30.0f, false}), QColor(64, 126, 200));
  EXPECT_EQ(view->point_color({0, 0, 30.0f, true}), QColor(255, 255, 255));
  w.findChild<QAction*>("cloud-time")->trigger();
  const nlohmann::json state = CaptureEventView(*w.views());
  EXPECT_EQ(state.at("cloud_color"), "time");
  w.findChild<QAction*>("cloud-polarity")->trigger();
  RestoreEventView(&w, w.views(), state);
  EXPECT_TRUE(w.views()->cloud_color_by_time());
  EXPECT_TRUE(w.findChild<QAction*>("cloud-time")->isChecked());
}

// The event view zooms about the cursor and pans; Shift + drag sets a region of
// interest that filters the window, goes to the TTC panel and into the session.
TEST(MainWindowTest, EventViewZoomPanAndRegionOfInterest) {
  MainWindow w;
  ASSERT_TRUE(OpenShown(w, QSize(1400, 900), QString::fromStdString(test::RealData("sample_ncars.dat"))));
  w.timeline()->seek(60000);
  auto* view = w.findChild<widgets::ImageView*>("EventImage");
  ASSERT_NE(view, nullptr);
  QApplication::processEvents();

  // Zoom: the wheel magnifies 1.25x per notch, keeping the pixel under the cursor.
  const QPointF anchor = view->to_widget(QPointF(30, 40));
  const QPointF under = view->to_image(anchor);
  QWheelEvent wheel(anchor, view->mapToGlobal(anchor.toPoint()), QPoint(), QPoint(0, 240), Qt::NoButton, Qt::NoModifier,
                    Qt::NoScrollPhase, false);
  QApplication::sendEvent(view, &wheel);
  EXPECT_DOUBLE_EQ(view->zoom(), 1.5625);
  EXPECT_NEAR(view->to_image(anchor).x(), under.x(), 1e-9);
  EXPECT_NEAR(view->to_image(anchor).y(), under.y(), 1e-9);
  // A middle-button drag pans: the image follows the mouse.
  const QPointF centre = view->zoom_centre();
  const QPoint from = view->to_widget(QPointF(50, 50)).toPoint();
  QTest::mousePress(view, Qt::MiddleButton, Qt::NoModifier, from);
  QMouseEvent drag(QEvent::MouseMove, QPointF(from + QPoint(40, 0)), Qt::NoButton, Qt::MiddleButton, Qt::NoModifier);
  QApplication::sendEvent(view, &drag);
  QTest::mouseRelease(view, Qt::MiddleButton, Qt::NoModifier, from + QPoint(40, 0));
  EXPECT_NEAR(view->zoom_centre().x(), centre.x() - 40 * view->image_per_widget(), 1e-6);
  EXPECT_DOUBLE_EQ(view->zoom_centre().y(), centre.y());
  for (QAction* a : w.findChildren<QAction*>())
    if (a->shortcut() == QKeySequence(Qt::CTRL | Qt::Key_0)) a->trigger();
  EXPECT_DOUBLE_EQ(view->zoom(), 1.0);

  // Shift + drag: the region of interest, in whole sensor pixels.
  const auto shift_drag = [&](QPointF a, QPointF b) {  // continuous image coordinates
    const QPointF half(0.5, 0.5);
    const QPoint pa = view->to_widget(a - half).toPoint(), pb = view->to_widget(b - half).toPoint();
    QTest::mousePress(view, Qt::LeftButton, Qt::ShiftModifier, pa);
    QMouseEvent move(QEvent::MouseMove, QPointF(pb), Qt::NoButton, Qt::LeftButton, Qt::ShiftModifier);
    QApplication::sendEvent(view, &move);
    QTest::mouseRelease(view, Qt::LeftButton, Qt::ShiftModifier, pb);
  };
  shift_drag(QPointF(20.2, 10.2), QPointF(69.7, 29.7));
  ASSERT_TRUE(w.views()->roi());
  EXPECT_EQ(*w.views()->roi(), QRect(20, 10, 50, 20));
  EXPECT_EQ(view->roi(), QRectF(20, 10, 50, 20));
  const EventSpan win = w.views()->sequence()->events->events.slice(60000 - 10000, 60000);
  size_t inside = 0;
  const Event* outside = nullptr;
  for (const Event& e : win) {
    if (e.x >= 20 && e.x < 70 && e.y >= 10 && e.y < 30) ++inside;
    else outside = &e;
  }
  ASSERT_NE(outside, nullptr);
  const std::string caption = view->caption().toStdString();
  EXPECT_NE(caption.find(std::to_string(inside) + " events of " + std::to_string(win.size()) + " in the ROI 20,10-70,30"),
            std::string::npos)
      << caption;
  EXPECT_NE(w.views()->event_readout(QPointF(outside->x + 0.5, outside->y + 0.5)).toStdString().find(": 0 events"),
            std::string::npos);
  // To the TTC panel as its fixed target box.
  w.findChild<QAction*>("roi-to-ttc")->trigger();
  EXPECT_EQ(w.ttc_panel()->fixed_box(), "20,10,70,30");
  EXPECT_TRUE(w.ttc_panel()->targets_fixed_box());
  // Kept in the session and restored.
  const nlohmann::json state = CaptureEventView(*w.views());
  EXPECT_EQ(state.at("roi"), nlohmann::json::array({20, 10, 70, 30}));
  w.findChild<QAction*>("roi-clear")->trigger();
  EXPECT_FALSE(w.views()->roi());
  EXPECT_TRUE(view->roi().isEmpty());
  EXPECT_EQ(view->caption().toStdString().find("ROI"), std::string::npos);
  RestoreEventView(&w, w.views(), state);
  EXPECT_EQ(w.views()->roi(), std::optional<QRect>(QRect(20, 10, 50, 20)));
  nlohmann::json bad = state;
  bad["roi"] = {20, 10, "x", 50};
  RestoreEventView(&w, w.views(), bad);
  EXPECT_FALSE(w.views()->roi());
  // In Annotate mode the left button draws boxes, not the ROI.
  w.set_mode(Mode::kAnnotate);
  shift_drag(QPointF(5, 5), QPointF(30, 30));
  EXPECT_FALSE(w.views()->roi());
}

// A scratch folder (this test's) with the N-CARS sample as ncars.dat and an image
// folder frames/ of blank 64x48 frames at these times (s); "" on failure.
std::string NcarsWithFrames(const std::vector<double>& times_s) {
  const std::string dir = test::ScratchDir("");
  std::filesystem::copy_file(test::RealData("sample_ncars.dat"), dir + "/ncars.dat",
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::create_directories(dir + "/frames");
  std::ofstream list(dir + "/frames/images.txt");
  list << "# t_s path\n";
  for (size_t k = 0; k < times_s.size(); ++k) {
    const std::string name = "f" + std::to_string(k) + ".png";
    if (!QImage(64, 48, QImage::Format_RGB888).save(QString::fromStdString(dir + "/frames/" + name))) return "";
    list << times_s[k] << ' ' << name << '\n';
  }
  return dir;
}

// View > RGB stream time offset: frames stamped on another clock are moved onto
// the event timeline (the view, its caption, the timeline's frame ticks and the
// frame RGB annotations are made on), and the session keeps the offset.
TEST(MainWindowTest, TheRgbStreamOffsetShiftsFramesAndIsKeptInTheSession) {
  const std::string dir = NcarsWithFrames({0.000, 0.050, 0.090});
  ASSERT_FALSE(dir.empty());
  const QString session = QString::fromStdString(dir + "/rgb.saccade");
  std::ofstream(session.toStdString())
      << R"({"saccade_session": 1, "sources": {"events": "ncars.dat", "frames": "frames"}})";
  const auto open = [&](MainWindow* w) {
    w->set_interactive(false);
    QSignalSpy ready(w, &MainWindow::ready);
    w->open_path(session);
    return ready.wait(20000) && ready[0][0].toBool();
  };
  {
    MainWindow w;
    ASSERT_TRUE(open(&w));
    auto* frame = w.findChild<widgets::ImageView*>("FrameImage");
    auto* ticks = w.findChild<widgets::TimelineWidget*>();
    ASSERT_NE(ticks, nullptr);
    EXPECT_EQ(ticks->markers(), (std::vector<qint64>{0, 50000, 90000}));
    w.timeline()->seek(45000);
    EXPECT_EQ(frame->caption(), "RGB frame 1  t = 0.050 s");
    // Within the same frame's interval the image is not decoded again.
    const qint64 decoded = frame->image().cacheKey();
    w.timeline()->seek(52000);
    EXPECT_EQ(frame->image().cacheKey(), decoded);
    w.timeline()->seek(45000);
    // 30 ms early: at 45 ms the views show the frame stamped 90 ms, now at 60 ms.
    EXPECT_EQ(w.annotations()->time_for("rgb"), 50000);
    w.views()->set_frames_offset_us(-30000);
    w.stream_offset_changed("frames");
    EXPECT_EQ(frame->caption(), "RGB frame 2  t = 0.060 s  (offset -30 ms)");
    // RGB annotations go to the frame shown (stamped 90 ms on its own clock), and
    // its keyframes are seeked to where it shows on the event timeline.
    EXPECT_EQ(w.annotations()->time_for("rgb"), 90000);
    EXPECT_EQ(w.annotations()->timeline_time("rgb", 90000), 60000);
    EXPECT_EQ(w.annotations()->timeline_time("event", 90000), 90000);
    // The pipelines that read frames get the same shift, and the calibration Verify step the offset.
    EXPECT_EQ(w.ttc_panel()->frames_shift_us(), std::optional<qint64>(-30000));
    EXPECT_EQ(w.detection_panel()->settings().frames_shift_us, std::optional<int64_t>(-30000));
    EXPECT_EQ(w.calibration()->verify()->frames_offset_us(), -30000);
    ASSERT_TRUE(w.session()->save().ok());
  }
  const auto saved = ReadSessionFile(session.toStdString());
  ASSERT_TRUE(saved.ok()) << saved.status().ToString();
  EXPECT_EQ(saved->offset_us("frames"), -30000);
  MainWindow w;
  ASSERT_TRUE(open(&w));
  EXPECT_EQ(w.views()->frames_offset_us(), -30000);
  EXPECT_EQ(w.findChild<widgets::TimelineWidget*>()->markers(), (std::vector<qint64>{-30000, 20000, 60000}));
}

// File > Add RGB stream: the frames join the session (relative to it) and the
// workspace reopens with them; a path that is no stream is refused and changes nothing.
TEST(MainWindowTest, AddingAnRgbStreamToASession) {
  const std::string dir = NcarsWithFrames({0.000, 0.050});
  ASSERT_FALSE(dir.empty());
  const QString session = QString::fromStdString(dir + "/events.saccade");
  std::ofstream(session.toStdString()) << R"({"saccade_session": 1, "sources": {"events": "ncars.dat"}})";
  MainWindow w;
  w.set_interactive(false);
  QSignalSpy ready(&w, &MainWindow::ready);
  {
    // Without a session file there is nowhere to add it.
    w.open_path(QString::fromStdString(dir + "/ncars.dat"));
    ASSERT_TRUE(ready.wait(20000) && ready.last()[0].toBool());
    EXPECT_EQ(w.session()->add_stream("frames", QString::fromStdString(dir + "/frames")).code(),
              StatusCode::kInvalidArgument);
  }
  w.open_path(session);
  ASSERT_TRUE(ready.wait(20000) && ready.last()[0].toBool());
  EXPECT_EQ(w.views()->sequence()->frames, nullptr);
  const Status bad = w.session()->add_stream("frames", QString::fromStdString(dir + "/nothing-here"));
  EXPECT_FALSE(bad.ok());
  EXPECT_FALSE(ReadSessionFile(session.toStdString())->sources.count("frames"));
  ASSERT_TRUE(w.session()->add_stream("frames", QString::fromStdString(dir + "/frames")).ok());
  EXPECT_EQ(ReadSessionFile(session.toStdString())->sources.at("frames"), "frames");
  w.reload();
  ASSERT_TRUE(ready.wait(20000) && ready.last()[0].toBool());
  ASSERT_NE(w.views()->sequence()->frames, nullptr);
  EXPECT_EQ(w.views()->sequence()->frames->size(), 2u);
  EXPECT_TRUE(w.source_watcher()->changed().isEmpty());
}

// File > Add stream > IMU, odometry and depth: checked when added (a bad log is
// refused by line), then plotted and shown after the reload.
TEST(MainWindowTest, AddingImuOdometryAndDepthStreams) {
  const std::string dir = NcarsWithFrames({});
  ASSERT_FALSE(dir.empty());
  {
    std::ofstream imu(dir + "/imu.csv");
    imu << "t_us,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n";
    for (int k = 0; k <= 20; ++k) imu << k * 5000 << ",0.5,0,-0.25,0,-9.81," << 0.01 * k << "\n";
    std::ofstream(dir + "/bad_imu.csv") << "t_us,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n0,1,2,3,4,5,6\n5000,1,2,x,4,5,6\n";
    std::ofstream odo(dir + "/odometry.csv");
    odo << "t_us,px,py,pz,qx,qy,qz,qw,vx,vy,vz\n";
    for (int k = 0; k <= 10; ++k) odo << k * 10000 << "," << 0.03 * k << ",0,0,0,0,0,1,3,4,0\n";
  }
  // Two 16-bit depth frames (mm): a near square (1 m) on a far wall (4 m), holes (0) in a corner.
  std::filesystem::create_directories(dir + "/depth");
  {
    std::ofstream list(dir + "/depth/images.txt");
    list << "# t_s path\n";
    for (int k = 0; k < 2; ++k) {
      cv::Mat d(48, 64, CV_16U, cv::Scalar(4000));
      d(cv::Rect(20, 10, 16, 16)).setTo(1000);
      d(cv::Rect(0, 0, 4, 4)).setTo(0);
      const std::string name = "d" + std::to_string(k) + ".png";
      ASSERT_TRUE(cv::imwrite(dir + "/depth/" + name, d));
      list << 0.04 * k << ' ' << name << '\n';
    }
  }
  const QString session = QString::fromStdString(dir + "/events.saccade");
  std::ofstream(session.toStdString()) << R"({"saccade_session": 1, "sources": {"events": "ncars.dat"}})";
  MainWindow w;
  w.set_interactive(false);
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(session);
  ASSERT_TRUE(ready.wait(20000) && ready.last()[0].toBool());
  EXPECT_TRUE(w.dock("DepthDock")->isHidden());
  EXPECT_EQ(w.plots()->find_plot("Gyroscope"), -1);
  const Status bad = w.session()->add_stream("imu", QString::fromStdString(dir + "/bad_imu.csv"));
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("bad_imu.csv"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("3"), std::string::npos) << bad.message();  // the line
  EXPECT_EQ(w.session()->add_stream("gps", QString::fromStdString(dir + "/imu.csv")).code(), StatusCode::kInvalidArgument);
  for (const char* role : {"imu", "odometry"})
    ASSERT_TRUE(w.session()->add_stream(role, QString::fromStdString(dir + "/" + role + ".csv")).ok()) << role;
  ASSERT_TRUE(w.session()->add_stream("depth", QString::fromStdString(dir + "/depth")).ok());
  const auto saved = ReadSessionFile(session.toStdString());
  ASSERT_TRUE(saved.ok());
  EXPECT_EQ(saved->sources.at("imu"), "imu.csv");
  EXPECT_EQ(saved->sources.at("depth"), "depth");
  w.reload();
  ASSERT_TRUE(ready.wait(20000) && ready.last()[0].toBool());

  widgets::PlotPanel* plots = w.plots();
  const int gyro = plots->find_plot("Gyroscope"), accel = plots->find_plot("Accelerometer");
  const int speed = plots->find_plot("Odometry speed");
  ASSERT_GE(gyro, 0);
  ASSERT_GE(accel, 0);
  ASSERT_GE(speed, 0);
  ASSERT_EQ(plots->series_count(gyro), 3);
  EXPECT_EQ(plots->series(gyro, 0).t_us.size(), 21u);
  EXPECT_DOUBLE_EQ(plots->value_at(gyro, 0, 12500), 0.5);
  EXPECT_DOUBLE_EQ(plots->value_at(gyro, 2, 40000), -0.25);
  EXPECT_NEAR(plots->value_at(accel, 2, 50000), 0.1, 1e-6);  // interpolated between samples
  EXPECT_DOUBLE_EQ(plots->value_at(speed, 0, 30000), 5.0);  // |(3, 4, 0)| m/s

  // The depth view: the frame nearest to the playhead, near red, far blue, holes black.
  EXPECT_FALSE(w.dock("DepthDock")->isHidden());
  w.timeline()->seek(45000);
  auto* depth = w.findChild<widgets::ImageView*>("DepthImage");
  ASSERT_NE(depth, nullptr);
  const QImage img = depth->image();
  ASSERT_EQ(img.size(), QSize(64, 48));
  EXPECT_TRUE(depth->caption().startsWith("Depth frame 1  t = 0.040 s  (to 4.00 m)")) << depth->caption().toStdString();
  const QColor near = img.pixelColor(28, 18), far = img.pixelColor(50, 40), hole = img.pixelColor(1, 1);
  EXPECT_GT(near.red(), near.blue());
  EXPECT_GT(far.blue(), far.red());
  EXPECT_EQ(hole, QColor(0, 0, 0));
  EXPECT_TRUE(w.source_watcher()->changed().isEmpty());

  // Offsets per stream: the IMU 10 ms late moves its plots, depth 30 ms early picks the later frame.
  w.views()->set_stream_offset_us("imu", 10000);
  w.stream_offset_changed("imu");
  EXPECT_NEAR(plots->value_at(accel, 2, 60000), 0.1, 1e-6);
  EXPECT_EQ(plots->series(gyro, 0).t_us.front(), 10000);
  w.timeline()->seek(15000);
  EXPECT_TRUE(depth->caption().startsWith("Depth frame 0  t = 0.000 s")) << depth->caption().toStdString();
  w.views()->set_stream_offset_us("depth", -30000);
  w.stream_offset_changed("depth");
  EXPECT_TRUE(depth->caption().startsWith("Depth frame 1  t = 0.010 s")) << depth->caption().toStdString();
  ASSERT_TRUE(w.session()->save().ok());
  const auto offsets = ReadSessionFile(session.toStdString());
  ASSERT_TRUE(offsets.ok());
  EXPECT_EQ(offsets->offset_us("imu"), 10000);
  EXPECT_EQ(offsets->offset_us("depth"), -30000);
  EXPECT_EQ(offsets->offset_us("frames"), 0);
}

// Demo mode hides the working docks and brings them back; Export video writes
// the window over the in/out range at the chosen rate and slow motion, and a
// cancelled export leaves no file.
TEST(MainWindowTest, DemoModeLayoutAndVideoExport) {
  MainWindow w;
  ASSERT_TRUE(OpenShown(w, QSize(1000, 701), QString::fromStdString(test::RealData("sample_ncars.dat"))));
  EXPECT_FALSE(w.dock("PipelinesDock")->isHidden());
  ASSERT_GT(w.plots()->plot_count(), 0);
  const double label_size = w.plots()->label_point_size(0);
  w.set_mode(Mode::kDemo);
  EXPECT_TRUE(w.demo()->active());
  EXPECT_DOUBLE_EQ(w.plots()->label_point_size(0), 1.5 * label_size);  // legible from the back of the room
  EXPECT_TRUE(w.dock("PipelinesDock")->isHidden());
  EXPECT_TRUE(w.dock("LogDock")->isHidden());
  EXPECT_FALSE(w.dock("TimelineDock")->isHidden());
  EXPECT_FALSE(w.timeline()->playing());  // no user at the screen: no auto-play
  w.set_mode(Mode::kInspect);
  EXPECT_FALSE(w.demo()->active());
  EXPECT_DOUBLE_EQ(w.plots()->label_point_size(0), label_size);
  EXPECT_FALSE(w.dock("PipelinesDock")->isHidden());

  w.timeline()->set_in(20000);
  w.timeline()->set_out(60000);
  w.timeline()->seek(70000);
  VideoExportOptions o;
  o.path = QString::fromStdString(test::ScratchDir("video_export") + "/demo.mp4");
  o.fps = 25;
  o.slow_motion = 25;  // 40 ms of events over 1 s of video
  o.from_us = w.timeline()->in_out().begin_us;
  o.to_us = w.timeline()->in_out().end_us;
  EXPECT_EQ(VideoFrameCount(o), 25);
  std::vector<double> reported;
  const Status st = w.demo()->export_video(o, [&](double f) {
    reported.push_back(f);
    return true;
  });
  ASSERT_TRUE(st.ok()) << st.ToString();
  ASSERT_EQ(reported.size(), 25u);
  EXPECT_DOUBLE_EQ(reported.back(), 1.0);
  EXPECT_EQ(w.timeline()->time(), 70000);  // the playhead is back
  cv::VideoCapture cap(o.path.toStdString());
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_COUNT), 25);
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_WIDTH), 1000);
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_HEIGHT), 700);  // even
  EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), 25, 1e-6);
  cv::Mat frame;
  ASSERT_TRUE(cap.read(frame));
  cv::Scalar mean, dev;
  cv::meanStdDev(frame, mean, dev);
  EXPECT_GT(dev[0], 5) << "the video's first frame looks blank";

  const QString cancelled = QString::fromStdString(test::ScratchDir("video_export") + "/cancelled.mp4");
  o.path = cancelled;
  const Status c = w.demo()->export_video(o, [](double f) { return f < 0.2; });
  EXPECT_EQ(c.code(), StatusCode::kCancelled);
  EXPECT_FALSE(QFileInfo::exists(cancelled));
  EXPECT_FALSE(QFileInfo::exists(cancelled + ".part.mp4"));
  o.fps = 0;
  EXPECT_EQ(w.demo()->export_video(o, {}).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace saccade::app
