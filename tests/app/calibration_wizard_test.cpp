// Calibrate mode's wizard end to end on a small calibration-rig sequence (the
// simulator's rig is the truth): poses found and shown, calibration in the
// background, the chart's bars excluded and recalibrated, residuals, coverage and
// the 3-D rig, events verified on the RGB frame, the rig exported in every format
// and attached to the session. Also the blinking pattern and the chart alone.
// SACCADE_CALIB_SCREENSHOTS=DIR writes a screenshot of each step there.
#include "app/gui/calibration_wizard.h"

#include <gtest/gtest.h>

#include <QLabel>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <algorithm>
#include <QFileInfo>
#include <QDockWidget>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTabWidget>
#include <QTest>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "app/gui/calibration_results.h"
#include "app/gui/calibration_verify.h"
#include "app/gui/main_window.h"
#include "app/gui/sequence_views.h"
#include "engine/core/rig.h"
#include "app/gui/timeline_controller.h"
#include "calibration/event_rgb.h"
#include "calibration/blink_latency.h"
#include "calibration/rig_files.h"
#include "engine/session/sequence.h"
#include "engine/sim/scenario.h"
#include "tests/support/test_data.h"
#include "widgets/corner_gallery.h"
#include "widgets/image_view.h"
#include "widgets/pattern_window.h"
#include "widgets/reprojection_chart.h"
#include "widgets/rig_view.h"

namespace saccade::app {
namespace {

void Shot(QWidget* w, const char* name) {
  const char* dir = std::getenv("SACCADE_CALIB_SCREENSHOTS");
  if (!dir) return;
  QApplication::processEvents();
  w->grab().save(QString(dir) + "/calibration-" + name + ".png");
}

TEST(PatternWindowTest, BlinksTheBoardItShowsAndSaysItsSize) {
  widgets::PatternWindow win;
  widgets::PatternWindow::Pattern p;
  p.squares_x = 10;
  p.squares_y = 7;
  p.square_px = 40;
  p.period_ms = 40;
  win.set_pattern(p);
  win.show_on(nullptr, false);
  win.resize(800, 600);
  EXPECT_TRUE(QTest::qWaitForWindowExposed(&win));
  QTest::qWait(200);
  EXPECT_GE(win.switches(), 4);  // a switch every 20 ms
  win.set_paused(true);
  EXPECT_TRUE(win.board_shown());
  const QImage board = win.grab().toImage();
  long black = 0;
  for (int y = 0; y < board.height(); ++y)
    for (int x = 0; x < board.width(); ++x) black += (board.pixel(x, y) & 0xFFFFFF) == 0;
  EXPECT_EQ(black, 35L * 40 * 40);  // half of the 70 squares, 40 px each side
  Shot(&win, "0-pattern-window");
  EXPECT_TRUE(win.info_text().contains("10x7 squares (board 9x6 inner corners), square 40 px"))
      << win.info_text().toStdString();
  const int before = win.switches();
  QTest::qWait(100);
  EXPECT_EQ(win.switches(), before);  // paused: the board stays
  EXPECT_TRUE(win.board_shown());
  // A 10 ms period is too fast for a 60 Hz monitor: the window says so.
  p.period_ms = 10;
  win.set_pattern(p);
  EXPECT_TRUE(win.warning_text().contains("use at least")) << win.warning_text().toStdString();
  QSignalSpy closed(&win, &widgets::PatternWindow::closed);
  QTest::keyClick(&win, Qt::Key_Escape);
  EXPECT_EQ(closed.count(), 1);
}

TEST(ReprojectionChartTest, ClickAndDragSelectBars) {
  widgets::ReprojectionChart chart;
  chart.resize(600, 240);
  chart.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&chart));
  chart.set_data({"a", "b", "c", "d"}, {0.1, 0.2, 0.9, 0.1}, {0.1, 0.3, 0.7, 0.2}, 0.5);
  EXPECT_NEAR(chart.mean_px(), (0.1 + 0.2 + 0.9 + 0.1 + 0.1 + 0.3 + 0.7 + 0.2) / 8, 1e-12);
  EXPECT_EQ(chart.above_threshold(), std::vector<int>{2});
  // Bars: taller for larger errors, the same scale for both cameras.
  EXPECT_NEAR(chart.bar_rect(2, 0).height() / chart.bar_rect(0, 0).height(), 9.0, 0.05);
  EXPECT_NEAR(chart.bar_rect(2, 1).height() / chart.bar_rect(2, 0).height(), 0.7 / 0.9, 0.01);
  QTest::mouseClick(&chart, Qt::LeftButton, {}, chart.bar_rect(2, 0).center().toPoint());
  EXPECT_EQ(chart.selection(), std::set<int>({2}));
  QTest::mouseClick(&chart, Qt::LeftButton, Qt::ControlModifier,
                    chart.bar_rect(0, 1).center().toPoint());
  EXPECT_EQ(chart.selection(), std::set<int>({0, 2}));
  QTest::mouseClick(&chart, Qt::LeftButton, Qt::ControlModifier,
                    chart.bar_rect(2, 1).center().toPoint());
  EXPECT_EQ(chart.selection(), std::set<int>({0}));
  QSignalSpy activated(&chart, &widgets::ReprojectionChart::pose_activated);
  QTest::mouseDClick(&chart, Qt::LeftButton, {}, chart.bar_rect(3, 0).center().toPoint());
  ASSERT_EQ(activated.count(), 1);
  EXPECT_EQ(activated[0][0].toInt(), 3);
}

struct SmallRig {
  std::string dir, session;
  Rig truth;
};

// The small rig of the end-to-end CLI test: 6 poses at half resolution.
const SmallRig& TheRig() {
  static const SmallRig r = [] {
    SmallRig x;
    x.dir = test::ScratchDir("") + "/rig";
    const sim::Scenario* s = sim::FindScenario("calibration-rig");
    sim::ScenarioParams p;
    p.seed = 3;
    p.options = {{"poses", "6"}, {"hold_s", "0.3"}, {"move_s", "0.2"}, {"scale", "0.5"}};
    EXPECT_TRUE(sim::Generate(*s, p, x.dir, Progress()).ok());
    x.session = x.dir + "/session.saccade";
    x.truth = *ReadRigJson(x.dir + "/rig.json");
    return x;
  }();
  return r;
}

TEST(CalibrationWizardTest, CalibratesTheSimulatedRigEndToEnd) {
  const SmallRig& rig = TheRig();
  MainWindow w;
  w.set_interactive(false);
  w.resize(1500, 950);
  w.show();
  {
    QSignalSpy ready(&w, &MainWindow::ready);
    w.open_path(QString::fromStdString(rig.session));
    ASSERT_TRUE(ready.wait(60000) && ready[0][0].toBool());
  }
  w.set_mode(Mode::kCalibrate);
  CalibrationWizard* wiz = w.calibration();
  ASSERT_NE(wiz, nullptr);
  EXPECT_TRUE(wiz->isVisible());
  EXPECT_FALSE(w.dock("PipelinesDock")->isVisible());  // the wizard takes their room
  EXPECT_FALSE(w.dock("SpaceTimeDock")->isVisible());
  EXPECT_TRUE(w.dock("TimelineDock")->isVisible());
  // The session's board filled the form.
  const auto board = wiz->board();
  ASSERT_TRUE(board.ok());
  EXPECT_EQ(board->inner_cols, 9);
  EXPECT_EQ(board->inner_rows, 6);
  EXPECT_DOUBLE_EQ(board->square_m, 0.04);
  EXPECT_EQ(wiz->blink().period_us, 10000);
  Shot(&w, "1-pattern");
  wiz->go_to(CalibrationWizard::kRecordings);
  Shot(&w, "2-recordings");

  // 3: poses, found in the background.
  QSignalSpy extracted(wiz->job(), &CalibrationJob::extracted);
  wiz->extract();
  EXPECT_EQ(wiz->step(), CalibrationWizard::kPoses);
  ASSERT_TRUE(extracted.wait(120000));
  ASSERT_TRUE(extracted[0][0].toBool()) << extracted[0][1].toString().toStdString();
  widgets::CornerGallery* g = wiz->gallery();
  ASSERT_EQ(g->entry_count(), 6u);  // one per still pose, none from the moves
  const auto usable = g->included_poses();
  ASSERT_GE(usable.size(), 5u);
  EXPECT_FALSE(g->thumbnail(usable[0]).isNull());
  for (const auto& p : wiz->job()->poses().poses) {
    // Every pose lies inside one of the simulator's still intervals (0.3 s hold every 0.5 s).
    const double t0 = p.still.t0_us / 1e6, t1 = p.still.t1_us / 1e6;
    const double k = std::round(t0 / 0.5);
    EXPECT_GE(t0, k * 0.5 - 0.011) << p.event.name;
    EXPECT_LE(t1, k * 0.5 + 0.3 + 0.011) << p.event.name;
  }
  g->setCurrentRow(usable[0]);
  // The session's frames run at 20 fps, locked to the 10 ms blink: the offset cannot be measured, and
  // the label says so (with why in its tooltip).
  auto* measured = wiz->findChild<QLabel*>("CalibrationMeasuredOffset");
  ASSERT_NE(measured, nullptr);
  EXPECT_TRUE(measured->isVisible());
  EXPECT_TRUE(measured->text().contains("not measured")) << measured->text().toStdString();
  EXPECT_TRUE(measured->toolTip().contains("locked")) << measured->toolTip().toStdString();
  Shot(&w, "3-poses");

  // 4-5: calibrate; the chart shows every pair.
  QSignalSpy calibrated(wiz->job(), &CalibrationJob::calibrated);
  wiz->calibrate();
  ASSERT_TRUE(calibrated.wait(120000));
  ASSERT_TRUE(calibrated[0][0].toBool()) << calibrated[0][1].toString().toStdString();
  EXPECT_EQ(wiz->step(), CalibrationWizard::kResults);
  const CalibrationOutcome& o = wiz->job()->outcome();
  widgets::ReprojectionChart* chart = wiz->results()->chart();
  ASSERT_EQ(chart->pose_count(), usable.size());
  for (size_t i = 0; i < usable.size(); ++i)
    EXPECT_EQ(chart->names()[i].toStdString(), o.result.stereo.pairs[i]);
  EXPECT_LT(o.result.stereo.first.rms_px, 0.3);
  EXPECT_LT(o.result.stereo.second.rms_px, 0.3);
  const auto diff = calib::CompareRigs(*wiz->rig(), rig.truth);
  EXPECT_LT(diff.rotation_deg, 0.3);
  EXPECT_LT(diff.translation_mm, 3.0);
  EXPECT_TRUE(wiz->results()->summary_text().contains("Stereo RMS"));
  EXPECT_TRUE(wiz->results()->summary_text().contains("paper 001's Eqs. 3-6"));
  EXPECT_TRUE(wiz->results()->summary_text().contains("mean px"));
  // The session has the true corners: the corner error is reported, per camera.
  ASSERT_TRUE(o.corner_error.has_value());
  EXPECT_EQ(o.corner_error->event_views, usable.size());
  EXPECT_GT(o.corner_error->event_rms_px, 0.01);
  EXPECT_LT(o.corner_error->event_rms_px, 0.4);
  EXPECT_LT(o.corner_error->rgb_rms_px, 0.3);
  EXPECT_TRUE(wiz->results()->summary_text().contains("Corners against the simulator's truth"));
  wiz->go_to(CalibrationWizard::kCalibrate);
  Shot(&w, "4-calibrate");
  wiz->go_to(CalibrationWizard::kResults);
  EXPECT_GT(calib::CoverageFraction(o.event_coverage), 0.3);
  EXPECT_EQ(cv::sum(o.event_coverage)[0], 54.0 * usable.size());
  EXPECT_LT(o.rectified_row_error_px, 0.5);
  EXPECT_NEAR(o.pattern_depth_m, 0.7, 0.2);  // the poses are 0.55-0.85 m from the screen
  // Residuals of the shown pose: a picture with the vectors.
  EXPECT_FALSE(wiz->results()->residual_view()->image().isNull());
  EXPECT_TRUE(wiz->results()->residual_view()->caption().contains("RMS"));
  Shot(&w, "5-results");
  wiz->results()->tabs()->setCurrentIndex(1);
  EXPECT_FALSE(wiz->results()->coverage_view()->image().isNull());
  Shot(&w, "5-coverage");
  // The selected pair rectified side by side, each in the event camera's size.
  const QImage rect = wiz->results()->rectified_view()->image();
  ASSERT_FALSE(rect.isNull());
  EXPECT_EQ(rect.width(), 2 * 320);
  EXPECT_EQ(rect.height(), 240);
  wiz->results()->tabs()->setCurrentIndex(2);
  Shot(&w, "5-rectified");
  wiz->results()->tabs()->setCurrentIndex(3);
  widgets::RigView* rv = wiz->results()->rig_view();
  EXPECT_EQ(rv->frustum_count(), 2);
  EXPECT_EQ(rv->board_count(), static_cast<int>(usable.size()));
  Shot(&w, "5-rig-camera-centric");
  wiz->results()->findChild<QCheckBox*>()->setChecked(true);
  EXPECT_EQ(rv->frustum_count(), 2 * static_cast<int>(usable.size()));
  EXPECT_EQ(rv->board_count(), 1);
  Shot(&w, "5-rig-pattern-centric");
  wiz->results()->tabs()->setCurrentIndex(0);

  // Click the worst bar, exclude it and recalibrate: one pose fewer.
  int worst = 0;
  for (size_t i = 0; i < o.event_residuals.size(); ++i)
    if (o.event_residuals[i].rms_px > o.event_residuals[static_cast<size_t>(worst)].rms_px)
      worst = static_cast<int>(i);
  const std::string worst_name = o.result.stereo.pairs[static_cast<size_t>(worst)];
  QTest::mouseClick(chart, Qt::LeftButton, {}, chart->bar_rect(worst, 0).center().toPoint());
  ASSERT_EQ(chart->selection(), std::set<int>({worst}));
  ASSERT_EQ(wiz->results()->selected_poses().size(), 1u);
  wiz->results()->findChild<QPushButton*>("ExcludeAndRecalibrate")->click();
  ASSERT_TRUE(calibrated.wait(120000));
  ASSERT_TRUE(calibrated[1][0].toBool()) << calibrated[1][1].toString().toStdString();
  ASSERT_EQ(chart->pose_count(), usable.size() - 1);
  for (const auto& n : chart->names()) EXPECT_NE(n.toStdString(), worst_name);
  EXPECT_EQ(g->included_poses().size(), usable.size() - 1);

  // 6: verify at the middle of the first pose's still interval.
  const auto& pose = wiz->job()->poses().poses[static_cast<size_t>(usable[1])];
  w.timeline()->seek((pose.still.t0_us + pose.still.t1_us) / 2);
  wiz->go_to(CalibrationWizard::kVerify);
  w.timeline()->seek((pose.still.t0_us + pose.still.t1_us) / 2 + 1000);
  CalibrationVerify* v = wiz->verify();
  EXPECT_GT(v->drawn_events(), 1000u);
  // The events of the blinking board land on the board in the RGB frame.
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (const auto& c : pose.rgb.corners)
    x0 = std::min(x0, c.x), y0 = std::min(y0, c.y), x1 = std::max(x1, c.x), y1 = std::max(y1, c.y);
  const float pad = 0.2f * (x1 - x0);  // one square and a bit beyond the inner corners
  const QImage vi = v->view()->image();
  long inside = 0, all = 0;
  for (int y = 0; y < vi.height(); ++y)
    for (int x = 0; x < vi.width(); ++x) {
      const QRgb c = vi.pixel(x, y) & 0xFFFFFF;
      if (c != (qRgb(80, 200, 255) & 0xFFFFFF) && c != (qRgb(255, 110, 60) & 0xFFFFFF)) continue;
      ++all;
      inside += x >= x0 - pad && x <= x1 + pad && y >= y0 - pad && y <= y1 + pad;
    }
  ASSERT_GT(all, 500);
  EXPECT_GT(static_cast<double>(inside) / all, 0.9);
  EXPECT_TRUE(v->figures_text().contains("paper 001"));
  Shot(&w, "6-verify");

  // 7: export in each format; each reads back as the rig found.
  const std::string out = test::ScratchDir("") + "/export";
  std::filesystem::create_directories(out);
  for (const char* name : {"rig.json", "rig.yml", "rig-camchain.yaml"}) {
    const std::string path = out + "/" + name;
    // Kalibr holds no k3: a rig whose k3 a four-coefficient refit cannot replace is refused.
    const bool kalibr = std::string(name).find("camchain") != std::string::npos;
    const auto fits = calib::FitRigToFormat(*wiz->rig(), calib::RigFormat::kKalibrCamchain);
    const bool refused = kalibr && std::any_of(fits.begin(), fits.end(), [](const calib::FormatFit& f) {
                           return f.refitted && f.max_px > calib::kMaxFormatRefitPx;
                         });
    const Status st = wiz->export_rig(QString::fromStdString(path));
    if (refused) {
      EXPECT_FALSE(st.ok());
      EXPECT_NE(st.message().find("--fix-k3"), std::string::npos) << st.message();
      continue;
    }
    ASSERT_TRUE(st.ok()) << name << ": " << st.message();
    const auto back = calib::ReadRigFile(path);
    ASSERT_TRUE(back.ok()) << name << ": " << back.status().message();
    EXPECT_LT(calib::CompareRigs(*back, *wiz->rig()).rotation_deg, 1e-6) << name;
    EXPECT_LT(calib::CompareRigs(*back, *wiz->rig()).translation_mm, 1e-6) << name;
  }
  EXPECT_FALSE(wiz->export_rig("").ok());
  // A rig file from elsewhere is verified like a calibrated one (here, the simulator's truth).
  const Rig found = *wiz->rig();
  ASSERT_TRUE(wiz->load_rig(QString::fromStdString(rig.dir + "/rig.json")).ok());
  EXPECT_EQ(wiz->step(), CalibrationWizard::kVerify);
  EXPECT_LT(calib::CompareRigs(*wiz->rig(), rig.truth).rotation_deg, 1e-9);
  EXPECT_GT(v->drawn_events(), 1000u);
  EXPECT_TRUE(v->figures_text().contains("Parallax"));
  EXPECT_FALSE(wiz->load_rig(QString::fromStdString(rig.dir + "/missing.json")).ok());
  wiz->calibrate();  // back to the calibrated rig
  {
    QSignalSpy again(wiz->job(), &CalibrationJob::calibrated);
    ASSERT_TRUE(again.wait(120000));
  }
  EXPECT_LT(calib::CompareRigs(*wiz->rig(), found).rotation_deg, 1e-9);
  wiz->go_to(CalibrationWizard::kExport);
  Shot(&w, "7-export");
  // Attach: the session names the rig and the sequence reloads with it.
  ASSERT_TRUE(wiz->export_rig(QString::fromStdString(rig.dir + "/rig_calibrated.json")).ok());
  QSignalSpy ready(&w, &MainWindow::ready);
  wiz->attach_to_session();
  ASSERT_TRUE(ready.wait(60000) && ready[0][0].toBool());
  const auto& seq = w.views()->sequence();
  ASSERT_TRUE(seq && seq->session && seq->rig);
  EXPECT_EQ(seq->session->rig, "rig_calibrated.json");
  EXPECT_NEAR(seq->rig->event_camera.fx(), wiz->rig()->event_camera.fx(), 1e-9);
  w.set_mode(Mode::kInspect);
  EXPECT_TRUE(w.dock("PipelinesDock")->isVisible());
  EXPECT_TRUE(w.dock("SpaceTimeDock")->isVisible());
}

// Without RGB frames the wizard calibrates the event camera alone through the same steps,
// passes over Verify and exports a rig holding the event camera only.
TEST(CalibrationWizardTest, AnEventCameraAloneWithoutRgbFrames) {
  const SmallRig& rig = TheRig();
  CalibrationWizard wiz;
  wiz.set_interactive(false);
  wiz.resize(1280, 800);
  wiz.findChild<QLineEdit*>("CalibrationEvents")->setText(QString::fromStdString(rig.dir + "/events.sxc"));
  wiz.findChild<QLineEdit*>("CalibrationFrames")->setText("");
  const auto board = wiz.board();
  ASSERT_TRUE(board.ok());
  QSignalSpy extracted(wiz.job(), &CalibrationJob::extracted);
  wiz.extract();
  ASSERT_TRUE(extracted.wait(120000));
  ASSERT_TRUE(extracted[0][0].toBool()) << extracted[0][1].toString().toStdString();
  EXPECT_TRUE(wiz.job()->poses().event_only);
  EXPECT_GE(wiz.gallery()->included_poses().size(), 5u);
  QSignalSpy calibrated(wiz.job(), &CalibrationJob::calibrated);
  wiz.calibrate();
  ASSERT_TRUE(calibrated.wait(120000));
  ASSERT_TRUE(calibrated[0][0].toBool()) << calibrated[0][1].toString().toStdString();
  ASSERT_TRUE(wiz.job()->outcome().event_only.has_value());
  EXPECT_EQ(wiz.step(), CalibrationWizard::kResults);
  EXPECT_TRUE(wiz.results()->summary_text().contains("The event camera alone"));
  // As calibrate event does: the simulated sensor's corners refined on the pixels' delays fit better.
  EXPECT_TRUE(wiz.results()->summary_text().contains("corners refined on the pixels' delays (RMS"))
      << wiz.results()->summary_text().toStdString();
  for (const auto& p : wiz.job()->poses().poses) {
    if (p.event.found) {
      EXPECT_EQ(p.event_by_lead.size(), calib::LatencyLeads().size()) << p.event.name;
    }
  }
  EXPECT_EQ(wiz.results()->chart()->pose_count(), wiz.job()->outcome().event_only->views.size());
  ASSERT_TRUE(wiz.rig().has_value());
  EXPECT_FALSE(wiz.rig()->has_rgb());
  EXPECT_LT(std::abs(wiz.rig()->event_camera.fx() / rig.truth.event_camera.fx() - 1), 0.01);
  Shot(&wiz, "event-only-results");
  wiz.go_to(CalibrationWizard::kVerify);
  EXPECT_EQ(wiz.step(), CalibrationWizard::kExport);  // nothing to verify on
  const std::string out = rig.dir + "/event_only.json";
  ASSERT_TRUE(wiz.export_rig(QString::fromStdString(out)).ok());
  auto back = calib::ReadRigFile(out);
  ASSERT_TRUE(back.ok());
  EXPECT_FALSE(back->has_rgb());
  EXPECT_FALSE(wiz.export_rig(QString::fromStdString(rig.dir + "/event_only.yml")).ok());  // OpenCV: two cameras
}

TEST(CalibrationWizardTest, BadInputIsRefusedWithTheNextStepToTake) {
  CalibrationWizard wiz;
  wiz.set_interactive(false);
  wiz.calibrate();
  EXPECT_TRUE(wiz.last_message().contains("Find the poses first"))
      << wiz.last_message().toStdString();
  wiz.extract();
  EXPECT_TRUE(wiz.last_message().contains("Give the event recording"))
      << wiz.last_message().toStdString();
  EXPECT_FALSE(wiz.export_rig("/tmp/x.json").ok());
  wiz.attach_to_session();
  EXPECT_TRUE(wiz.last_message().contains("calibrate first"));
  // A recording that is not there: the job fails and names it.
  wiz.findChild<QLineEdit*>("CalibrationEvents")->setText("/nonexistent/events.raw");
  wiz.findChild<QLineEdit*>("CalibrationFrames")->setText("/nonexistent/frames");
  QSignalSpy extracted(wiz.job(), &CalibrationJob::extracted);
  wiz.extract();
  ASSERT_TRUE(extracted.wait(20000));
  EXPECT_FALSE(extracted[0][0].toBool());
  EXPECT_TRUE(wiz.last_message().contains("/nonexistent/events.raw"))
      << wiz.last_message().toStdString();
}

TEST(CalibrationWizardTest, TheFisheyeModelDisablesTheTermsItDoesNotHave) {
  CalibrationWizard wiz;
  auto* model = wiz.findChild<QComboBox*>("CalibrationModel");
  auto* k3 = wiz.findChild<QCheckBox*>("CalibrationFixK3");
  ASSERT_NE(model, nullptr);
  ASSERT_NE(k3, nullptr);
  k3->setChecked(true);
  model->setCurrentIndex(1);  // equidistant
  EXPECT_FALSE(k3->isEnabled());
  EXPECT_FALSE(k3->isChecked());
  model->setCurrentIndex(0);
  EXPECT_TRUE(k3->isEnabled());
}

TEST(CalibrationWizardTest, TheExportStepSaysWhatKalibrCannotHoldBeforeWriting) {
  CalibrationWizard wiz;
  const std::string dir = test::ScratchDir("");
  // A rig whose first camera has OpenCV's stereo samples' k3 (0.0718).
  Rig rig;
  rig.event_camera = CameraModel(640, 480, 533.0, 533.0, 341.6, 234.3, DistortionModel::kRadTan,
                                 {-0.285, 0.0, 0.001, -0.0003, 0.0718});
  rig.rgb_camera = CameraModel(640, 480, 536.0, 536.0, 326.5, 250.2, DistortionModel::kRadTan,
                               {-0.28, 0.1, 0.0, 0.0, 0.0});
  rig.rgb_from_event.translation = Eigen::Vector3d(-3.3, 0.04, 0.0);
  ASSERT_TRUE(WriteRigJson(dir + "/k3.json", rig).ok());
  ASSERT_TRUE(wiz.load_rig(QString::fromStdString(dir + "/k3.json")).ok());
  wiz.go_to(CalibrationWizard::kExport);
  auto* format = wiz.findChild<QComboBox*>("ExportFormat");
  auto* note = wiz.findChild<QLabel*>("ExportFormatNote");
  ASSERT_NE(format, nullptr);
  ASSERT_NE(note, nullptr);
  format->setCurrentIndex(0);
  EXPECT_TRUE(note->text().isEmpty());
  format->setCurrentIndex(2);  // Kalibr
  EXPECT_TRUE(note->text().contains("cannot be dropped")) << "[" << note->text().toStdString() << "]";
  EXPECT_TRUE(note->text().contains("Fix k3")) << note->text().toStdString();
  const QString camchain = QString::fromStdString(dir + "/rig-camchain.yaml");
  const Status st = wiz.export_rig(camchain);
  EXPECT_FALSE(st.ok());
  EXPECT_FALSE(QFileInfo::exists(camchain));
}

// The wizard is drawn in the workstation's dark theme (its documentation
// screenshots come from this test binary, which applies the same theme).
TEST(CalibrationWizardTest, TheWizardFollowsTheApplicationTheme) {
  CalibrationWizard wiz;
  wiz.resize(900, 600);
  wiz.show();
  QApplication::processEvents();
  const QImage img = wiz.grab().toImage().convertToFormat(QImage::Format_RGB32);
  double sum = 0;
  for (int y = 0; y < img.height(); y += 4)
    for (int x = 0; x < img.width(); x += 4) sum += qGray(img.pixel(x, y));
  const double mean = sum / ((img.height() / 4 + 1) * (img.width() / 4 + 1));
  EXPECT_LT(mean, 90) << "mean grey " << mean << ": not the dark theme";
}

}  // namespace
}  // namespace saccade::app
