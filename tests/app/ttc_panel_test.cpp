// The TTC pipeline panel on the built-in demo: a run over the range fills the TTC
// plot estimate by estimate, and the final curve is what saccade-cli ttc prints
// for the same options; the comparison table exports; the playhead estimate comes
// back with its IWE images.
#include "app/gui/ttc_panel.h"

#include <gtest/gtest.h>

#include <QAction>
#include <QLabel>
#include <QApplication>
#include <QSignalSpy>
#include <QTableWidget>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "app/cli/cli_app.h"
#include "app/gui/main_window.h"
#include "app/gui/sequence_job.h"
#include "app/gui/timeline_controller.h"
#include "app/gui/ttc_job.h"
#include "tests/app/image_checks.h"
#include "tests/support/test_data.h"
#include "widgets/image_view.h"
#include "widgets/plot_panel.h"

namespace saccade::app {
namespace {

std::vector<std::vector<double>> ReadCsv(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    // The numeric columns (the last one, the reason, is text); an empty cell is no value.
    for (int col = 0; col < 10 && std::getline(ss, cell, ','); ++col)
      r.push_back(cell.empty() ? NAN : cell == "inf" ? INFINITY : std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

// Opens the built-in demo (generated into the test cache on first use).
bool OpenDemo(MainWindow& w) {
  w.show();
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_demo("forward-collision");
  return ready.wait(120000) && ready[0][0].toBool();
}

TEST(TtcPanelTest, TheRunsEstimateAtThePlayheadSaysWhyWhereThereIsNone) {
  std::vector<ttc::TtcEstimate> run(3);
  run[0].t_us = 1000000, run[0].valid = true, run[0].a = Eigen::Vector3d(0, 0, 0.5), run[0].ttc_s = 2.0;
  run[1].t_us = 1050000, run[1].valid = false, run[1].reason = "TTC 42.00 s outside the gate 0.10 .. 30.00 s";
  run[1].fallback = true, run[1].ttc_s = 2.0;  // the held value the plot shows
  run[2].t_us = 1100000, run[2].valid = true, run[2].a = Eigen::Vector3d(0, 0, -0.01);
  EXPECT_EQ(RunEstimateAt("ettc", run, 999999, 100000), "");
  EXPECT_EQ(RunEstimateAt("ettc", run, 1020000, 100000), "ettc at 1.000 s: TTC 2.00 s");
  EXPECT_EQ(RunEstimateAt("ettc", run, 1050000, 100000),
            "ettc at 1.050 s: no estimate: TTC 42.00 s outside the gate 0.10 .. 30.00 s");
  EXPECT_EQ(RunEstimateAt("ettc", run, 1150000, 100000), "ettc at 1.100 s: divergence -0.0100 /s, no TTC");
  EXPECT_EQ(RunEstimateAt("ettc", run, 1300000, 100000), "");  // too old
}

TEST(TtcPanelTest, PlayheadTextSaysWhyAndShowsNoNumbersForAnInvalidEstimate) {
  ttc::TtcEstimate e;
  e.valid = false;
  e.reason = "31 contour points on the time surface; at least 40 needed";
  e.n_events = 5000;
  e.a = Eigen::Vector3d(0.1, 0.2, 0.5);  // left over from a failed solve: never shown
  const QString bad = PlayheadEstimateText(e);
  EXPECT_TRUE(bad.startsWith("No estimate: 31 contour points")) << bad.toStdString();
  EXPECT_FALSE(bad.contains("TTC")) << bad.toStdString();
  EXPECT_FALSE(bad.contains("0.5")) << bad.toStdString();
  EXPECT_FALSE(bad.contains("-1")) << bad.toStdString();
  e.valid = true;
  e.reason.clear();
  e.init = "grid";
  e.ttc_s = 2.0;
  const QString good = PlayheadEstimateText(e);
  EXPECT_TRUE(good.startsWith("TTC 2.000 s")) << good.toStdString();
  EXPECT_TRUE(good.contains("a_z 0.5000 /s")) << good.toStdString();
  EXPECT_TRUE(good.contains("CMax from grid")) << good.toStdString();
  EXPECT_TRUE(good.contains("FoE 0.200, 0.400")) << good.toStdString();
  // A method that estimates the scale change only shows no FoE.
  e.has_foe = false;
  e.a = Eigen::Vector3d(0, 0, 0.5);
  const QString scale_only = PlayheadEstimateText(e);
  EXPECT_FALSE(scale_only.contains("FoE 0.000")) << scale_only.toStdString();
  EXPECT_TRUE(scale_only.contains("no FoE")) << scale_only.toStdString();
  e.has_foe = true;
  e.a = Eigen::Vector3d(0.1, 0.2, -0.01);
  EXPECT_TRUE(PlayheadEstimateText(e).startsWith("No TTC: no expansion")) << PlayheadEstimateText(e).toStdString();
}

TEST(TtcPanelTest, RunOverRangeFillsThePlotProgressivelyAndMatchesTheCli) {
  MainWindow w;
  ASSERT_TRUE(OpenDemo(w));
  TtcPanel* panel = w.ttc_panel();
  panel->set_method(ttc::TtcMethod::kEttc);
  widgets::PlotPanel* plots = w.plots();

  std::vector<int> sizes;  // points of the live TTC curve after each estimate
  QObject::connect(panel->job(), &TtcJob::estimated, panel, [&](const QString&, qint64, double, double, bool) {
    const int p = plots->find_plot("Time to collision");
    for (int s = 0; p >= 0 && s < plots->series_count(p); ++s)
      if (plots->series(p, s).name == "TTC ettc") sizes.push_back(static_cast<int>(plots->series(p, s).t_us.size()));
  });
  QSignalSpy finished(panel->job(), &TtcJob::finished);
  panel->run_range();
  ASSERT_TRUE(finished.wait(120000));
  ASSERT_TRUE(finished[0][0].toBool()) << finished[0][1].toString().toStdString();
  ASSERT_GE(sizes.size(), 10u);
  for (size_t i = 0; i < sizes.size(); ++i) EXPECT_EQ(sizes[i], static_cast<int>(i) + 1);  // one point per estimate

  // The same options through saccade-cli.
  const std::string dir = test::ScratchDir("");
  const std::string csv = dir + "/ettc.csv";
  const std::string session = SequenceJob::DemoFolder("forward-collision").toStdString() + "/session.saccade";
  std::ostringstream out, err;
  ASSERT_EQ(cli::RunCli({"saccade-cli", "ttc", session, "--method", "ettc", "--growth-px", "40", "--step-us", "50000",
                         "--to", std::to_string(w.timeline()->range().end_us), "--csv", csv},
                        out, err),
            0)
      << err.str();
  const auto rows = ReadCsv(csv);
  const int p = plots->find_plot("Time to collision");
  ASSERT_GE(p, 0);
  const widgets::TimeSeries* curve = nullptr;
  for (int s = 0; s < plots->series_count(p); ++s)
    if (plots->series(p, s).name == "TTC ettc") curve = &plots->series(p, s);
  ASSERT_NE(curve, nullptr);
  ASSERT_EQ(curve->t_us.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(curve->t_us[i], static_cast<qint64>(rows[i][0]));
    // An estimate gated out is plotted at the value it falls back to (the CLI's fallback_ttc_s).
    const double cli = std::min(rows[i][8] != 0 ? rows[i][1] : rows[i][9], 10.0);
    if (std::isfinite(cli)) {
      EXPECT_NEAR(curve->value[i], cli, 1e-6 * cli) << i;
    }
  }
  // The IWE-contrast plot got the same estimates.
  const int c = plots->find_plot("IWE contrast");
  ASSERT_GE(c, 0);
  EXPECT_EQ(plots->series(c, 0).t_us.size(), rows.size());
  // The one-method table row scores against the demo's ground truth.
  ASSERT_EQ(panel->job()->table().size(), 1u);
  EXPECT_TRUE(std::isfinite(panel->job()->table()[0].error.mean_percent));
  EXPECT_NE(panel->table_markdown().indexOf("| ettc |"), -1);
  EXPECT_TRUE(panel->table_csv().startsWith("method,estimates,valid,compared,left_out_no_ttc,left_out_no_gt,e_ttc_percent"));
  // Scrubbed to an estimate, the panel says what the run found there.
  panel->set_time(static_cast<qint64>(rows[4][0]) + 10000);
  auto* at = panel->findChild<QLabel*>("ttc-run-at-time");
  ASSERT_NE(at, nullptr);
  const std::string text = at->text().toStdString();
  EXPECT_EQ(text.rfind("ettc at " + QString::number(rows[4][0] * 1e-6, 'f', 3).toStdString() + " s: ", 0), 0u) << text;
  w.grab().save(QString::fromStdString(dir + "/ttc-run.png"));  // for a person to look at
}

TEST(TtcPanelTest, PlayheadEstimateShowsTheWarpedImage) {
  MainWindow w;
  ASSERT_TRUE(OpenDemo(w));
  TtcPanel* panel = w.ttc_panel();
  QSignalSpy result(panel->job(), &TtcJob::playhead_result);
  panel->set_at_playhead(true);
  w.timeline()->seek(2000000);
  ASSERT_TRUE(result.wait(30000));
  const QString text = result.back()[1].toString();
  EXPECT_TRUE(text.startsWith("TTC ")) << text.toStdString();
  const QImage before = result.back()[2].value<QImage>(), after = result.back()[3].value<QImage>();
  ASSERT_FALSE(after.isNull());
  EXPECT_EQ(before.size(), after.size());
  // The event canvas shows the focus of expansion, the region and both IWEs; the RGB canvas the FoE.
  QApplication::processEvents();
  auto* event_view = w.findChild<widgets::ImageView*>("EventImage");
  auto* frame_view = w.findChild<widgets::ImageView*>("FrameImage");
  ASSERT_NE(event_view, nullptr);
  ASSERT_NE(frame_view, nullptr);
  EXPECT_EQ(event_view->marker_count(), 1u);
  EXPECT_EQ(event_view->inset_count(), 2u);
  EXPECT_EQ(frame_view->marker_count(), 1u);
  // The estimate's flow field as arrows over the region, pointing away from the FoE (expansion).
  ASSERT_FALSE(event_view->paths().empty());
  const QPointF foe_px = result.back()[4].toPointF();
  for (const widgets::OverlayPath& arrow : event_view->paths()) {
    ASSERT_EQ(arrow.points.size(), 2u);
    EXPECT_TRUE(arrow.arrow);
    const QPointF from = arrow.points[0] - foe_px, d = arrow.points[1] - arrow.points[0];
    EXPECT_GT(from.x() * d.x() + from.y() * d.y(), 0) << "an arrow points towards the FoE";
  }
  w.resize(1600, 1000);
  QApplication::processEvents();
  if (const char* shot = std::getenv("SACCADE_TTC_SCREENSHOT")) w.grab().save(shot);
  // The demo drives straight ahead: the FoE is near the principal point (224, 126 at 448x252).
  const QPointF foe = result.back()[4].toPointF();
  EXPECT_NEAR(foe.x(), 223.5, 25);
  EXPECT_NEAR(foe.y(), 125.5, 25);

  // The IWE representation: the event window carried to the playhead by the
  // estimate. Over 200 ms the car's edges are smeared outwards unwarped and sharp
  // warped, so more of the region stays empty (dark).
  ASSERT_TRUE(w.views()->ttc_overlay() && w.views()->ttc_overlay()->a);
  w.findChild<QAction*>("window-200000us")->trigger();
  w.findChild<QAction*>("rep-iwe")->trigger();
  ASSERT_TRUE(w.views()->iwe_representation());
  EXPECT_TRUE(w.views()->iwe_warped());
  EXPECT_TRUE(event_view->caption().startsWith("IWE, warped by the TTC estimate")) << event_view->caption().toStdString();
  const QRect region = w.views()->ttc_overlay()->region.toAlignedRect();
  const auto dark = [&](const QImage& img) { return test::FractionNear(img, QColor(0, 0, 0), 8, region); };
  const QImage warped = event_view->image();
  TtcOverlay unwarped = *w.views()->ttc_overlay();
  unwarped.a.reset();
  w.views()->set_ttc_overlay(unwarped);
  EXPECT_FALSE(w.views()->iwe_warped());
  EXPECT_TRUE(event_view->caption().startsWith("IWE, unwarped")) << event_view->caption().toStdString();
  const QImage smeared = event_view->image();
  EXPECT_EQ(warped.size(), smeared.size());
  EXPECT_GT(dark(warped), dark(smeared) + 0.02) << dark(warped) << " vs " << dark(smeared);
  w.findChild<QAction*>("rep-polarity")->trigger();
  EXPECT_FALSE(w.views()->iwe_representation());

  panel->set_at_playhead(false);
  EXPECT_EQ(event_view->marker_count(), 0u);
  EXPECT_EQ(event_view->inset_count(), 0u);
}

}  // namespace
}  // namespace saccade::app
