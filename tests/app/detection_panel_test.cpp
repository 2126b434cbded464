// The detection panel on a small synthetic session (a 20 px square drifting at
// 0.5 px/ms across a 346x260 sensor, with its GT boxes): a range run of each method fills the
// metrics table and the plots, and its boxes are drawn at the playhead; the
// playhead detection comes back with its boxes and the MREQ image.
#include "app/gui/detection_panel.h"

#include <gtest/gtest.h>

#include <QSignalSpy>
#include <QTableWidget>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "app/gui/main_window.h"
#include "app/gui/sequence_views.h"
#include "app/gui/timeline_controller.h"
#include "engine/io/boxes.h"
#include "tests/support/detection_scenes.h"
#include "tests/support/test_data.h"
#include "widgets/plot_panel.h"
#include "widgets/space_time_view.h"
#include "widgets/image_view.h"

namespace saccade::app {
namespace {

std::string SquareSession() {
  test::CrossingSquare sq;
  sq.x_start = 30, sq.speed_px_ms = 0.5, sq.t_begin_us = 40000, sq.t_end_us = 160000, sq.duration_us = 200000, sq.seed = 99;
  return test::WriteCrossingSquareSession(test::ScratchDir("detection_panel_session"), sq);
}

bool Open(MainWindow& w, const std::string& session) {
  w.show();
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(QString::fromStdString(session));
  return ready.wait(30000) && ready[0][0].toBool();
}

// A metric of the last range run, as the job computed it; the table must list
// every metric, under the same name.
double Metric(const DetectionPanel* panel, const QString& name) {
  const auto& metrics = panel->job()->metrics();
  const QTableWidget* t = panel->table();
  EXPECT_EQ(t->rowCount(), static_cast<int>(metrics.size()));
  for (size_t i = 0; i < metrics.size(); ++i) {
    if (metrics[i].name != name) continue;
    EXPECT_EQ(t->item(static_cast<int>(i), 0)->text(), name);
    return metrics[i].value;
  }
  ADD_FAILURE() << "no metric named " << name.toStdString();
  return std::nan("");
}

TEST(DetectionPanelTest, RangeRunsFillTheTableAndDrawTheirBoxesAtThePlayhead) {
  MainWindow w;
  ASSERT_TRUE(Open(w, SquareSession()));
  DetectionPanel* panel = w.detection_panel();
  ASSERT_TRUE(panel->isEnabled());
  for (DetectionMethod m : {DetectionMethod::kDbscan, DetectionMethod::kMreq, DetectionMethod::kFalanga}) {
    panel->set_method(m);
    QSignalSpy finished(panel->job(), &DetectionJob::finished);
    panel->run_range();
    ASSERT_TRUE(finished.wait(60000));
    ASSERT_TRUE(finished[0][0].toBool()) << finished[0][1].toString().toStdString();
    if (m == DetectionMethod::kDbscan) {
      EXPECT_GT(Metric(panel, "AP@0.1 (moving GT)"), 0.9);
    } else {
      EXPECT_GE(Metric(panel, "accuracy NOD/NOR"), 0.9) << DetectionMethodName(m);
      EXPECT_GE(Metric(panel, "NOR"), 5);
    }
    EXPECT_GT(Metric(panel, "ms per window (mean)"), 0.0);
    const int p = w.plots()->find_plot("Detections per window");
    ASSERT_GE(p, 0);
    EXPECT_EQ(w.plots()->series(p, 0).t_us.size(), panel->job()->windows().size());
    // Scrubbing to the middle of the crossing shows the detection of that window.
    w.timeline()->seek(100000);
    QCoreApplication::processEvents();
    const auto& overlay = w.views()->detection_overlay();
    ASSERT_TRUE(overlay.has_value()) << DetectionMethodName(m);
    ASSERT_FALSE(overlay->boxes.empty()) << DetectionMethodName(m);
    // At 100 ms the square covers x = 60..80, y = 120..140: the window's box
    // meets it (DBSCAN's reaches eps further to noise border points; falanga's
    // may hold only one of the square's two edges).
    const QRectF& b = overlay->boxes[0];
    EXPECT_TRUE(b.intersects(QRectF(60, 120, 20, 20))) << DetectionMethodName(m);
    EXPECT_LE(b.top(), 125) << DetectionMethodName(m);
    EXPECT_GE(b.bottom(), 135) << DetectionMethodName(m);
    if (m != DetectionMethod::kDbscan) {
      // The obstacle's trail and velocity: the square moves 0.5 px/ms to the right.
      ASSERT_GE(overlay->trail.size(), 2u) << DetectionMethodName(m);
      EXPECT_NEAR(overlay->velocity_px_s.x(), 500, 150) << DetectionMethodName(m);
      EXPECT_NEAR(overlay->velocity_px_s.y(), 0, 100) << DetectionMethodName(m);
      auto* view = w.findChild<widgets::ImageView*>("EventImage");
      ASSERT_EQ(view->paths().size(), 2u);  // the trail and the velocity arrow
      EXPECT_TRUE(view->paths()[1].arrow);
      // In 3-D, the trail's points inside the cloud's 30 ms.
      w.views()->show_cloud(100000);
      size_t inside = 0;
      for (qint64 t : overlay->trail_t_us) inside += t >= 70000 && t <= 100000;
      EXPECT_EQ(w.space_time_view()->track_points(), inside >= 2 ? inside : 0u);
    }
  }
  if (const char* shot = std::getenv("SACCADE_DETECTION_SCREENSHOT")) w.grab().save(shot);
}

TEST(DetectionPanelTest, PlayheadDetectionReturnsBoxesAndTheEventImage) {
  MainWindow w;
  ASSERT_TRUE(Open(w, SquareSession()));
  DetectionPanel* panel = w.detection_panel();
  panel->set_method(DetectionMethod::kMreq);
  QSignalSpy result(panel->job(), &DetectionJob::playhead_result);
  w.timeline()->seek(90000);
  panel->set_at_playhead(true);
  ASSERT_TRUE(result.wait(20000));
  const auto boxes = result[0][1].value<std::vector<QRectF>>();
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NEAR(boxes[0].center().x(), 62.5, 8);  // the square swept x = 50..75 in the 10 ms window
  EXPECT_FALSE(result[0][2].value<QImage>().isNull());
  QCoreApplication::processEvents();
  ASSERT_TRUE(w.views()->detection_overlay().has_value());
  EXPECT_FALSE(w.views()->detection_overlay()->image.isNull());
  panel->set_at_playhead(false);
}

}  // namespace
}  // namespace saccade::app
