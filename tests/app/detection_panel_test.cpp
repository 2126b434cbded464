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
#include <filesystem>
#include <fstream>

#include "app/gui/main_window.h"
#include "app/gui/sequence_views.h"
#include "app/gui/timeline_controller.h"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/detect/hog_svm.h"
#include "engine/io/boxes.h"
#include "engine/core/rig.h"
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

// The square session with RGB frames every 10 ms (a bright square on noise where
// the events see it, through an identity rig), RGB GT boxes, and a HOG-SVM
// model trained on those frames.
std::string SquareSessionWithFrames(std::string* model) {
  test::CrossingSquare sq;
  // Slower than the other tests' square and without background events, so that
  // a 33 ms window's DBSCAN box fits it (noise within eps joins the cluster).
  sq.x_start = 50, sq.speed_px_ms = 0.15, sq.t_begin_us = 40000, sq.t_end_us = 160000, sq.duration_us = 200000, sq.seed = 99;
  sq.noise_every_us = 0;
  const std::string dir = test::ScratchDir("detection_panel_frames");
  if (test::WriteCrossingSquareSession(dir, sq).empty()) return "";
  auto gt = io::ReadBoxes(dir + "/boxes.csv");
  if (!gt.ok()) return "";
  std::filesystem::create_directories(dir + "/frames");
  std::ofstream list(dir + "/frames/images.txt");
  list << "# t_s path\n";
  std::vector<detect::LabelledFrame> train;
  std::vector<io::Box> all = *gt;
  cv::RNG rng(5);
  for (int k = 0; k <= 20; ++k) {
    const int64_t t = k * 10000;
    detect::LabelledFrame f;
    f.bgr = cv::Mat(sq.height, sq.width, CV_8UC3);
    rng.fill(f.bgr, cv::RNG::NORMAL, cv::Scalar::all(90), cv::Scalar::all(15));
    for (const io::Box& b : *gt) {
      if (b.t_us != t) continue;
      cv::rectangle(f.bgr, cv::Rect2d(b.x, b.y, b.w, b.h), cv::Scalar::all(230), cv::FILLED);
      io::Box r = b;
      r.camera = "rgb";
      all.push_back(r);
      f.boxes.emplace_back(b.x, b.y, b.w, b.h);
      f.labels.push_back(b.label);
    }
    char name[32];
    std::snprintf(name, sizeof name, "f%02d.png", k);
    cv::imwrite(dir + "/frames/" + name, f.bgr);
    list << t * 1e-6 << " " << name << "\n";
    train.push_back(std::move(f));
  }
  list.close();
  if (!io::WriteBoxesCsv(dir + "/boxes.csv", all).ok()) return "";
  Rig rig;
  rig.event_camera = rig.rgb_camera = CameraModel::Ideal(sq.width, sq.height, 300);
  if (!WriteRigJson(dir + "/rig.json", rig).ok()) return "";
  auto m = detect::TrainHogSvm(train);
  if (!m.ok() || !detect::SaveHogSvm(dir + "/model.json", *m).ok()) return "";
  *model = dir + "/model.json";
  std::ofstream(dir + "/session.saccade") << R"({"saccade_session": 1, "sources": {"events": "events.h5", "frames": "frames"},)"
                                          << R"( "gt": {"boxes": "boxes.csv"}, "rig": "rig.json"})";
  return dir + "/session.saccade";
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

TEST(DetectionPanelTest, FieldsAMethodDoesNotUseAreDisabled) {
  MainWindow w;
  ASSERT_TRUE(Open(w, SquareSession()));
  DetectionPanel* panel = w.detection_panel();
  const auto enabled = [&](const char* name) {
    QWidget* f = panel->findChild<QWidget*>(name);
    EXPECT_NE(f, nullptr) << name;
    return f && f->isEnabled();
  };
  struct Row {
    DetectionMethod method;
    bool dbscan, mreq;
  };
  for (const Row& r : {Row{DetectionMethod::kDbscan, true, false}, Row{DetectionMethod::kMreq, false, true},
                       Row{DetectionMethod::kFast, false, false}, Row{DetectionMethod::kFalanga, false, false}}) {
    panel->set_method(r.method);
    const std::string m = DetectionMethodName(r.method);
    EXPECT_EQ(enabled("DetectionEps"), r.dbscan) << m;
    EXPECT_EQ(enabled("DetectionMinPts"), r.dbscan) << m;
    EXPECT_EQ(enabled("DetectionSplitGap"), r.dbscan) << m;
    EXPECT_EQ(enabled("DetectionQueueK"), r.mreq) << m;
    EXPECT_EQ(enabled("DetectionN"), r.mreq) << m;
  }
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

TEST(DetectionPanelTest, AClassifierLabelsTheProposalsOnTheRgbFramesPerClassAndThreshold) {
  std::string model;
  const std::string session = SquareSessionWithFrames(&model);
  ASSERT_FALSE(session.empty());
  MainWindow w;
  ASSERT_TRUE(Open(w, session));
  DetectionPanel* panel = w.detection_panel();
  panel->set_method(DetectionMethod::kDbscan);
  panel->set_classifier(QString::fromStdString(model));
  QSignalSpy finished(panel->job(), &DetectionJob::finished);
  panel->run_range();
  ASSERT_TRUE(finished.wait(60000));
  ASSERT_TRUE(finished[0][0].toBool()) << finished[0][1].toString().toStdString();
  const auto& cm = panel->job()->class_metrics();
  ASSERT_EQ(cm.size(), 1u);
  EXPECT_EQ(cm[0].label, "ball");
  ASSERT_EQ(cm[0].ap_at.size(), DetectionJob::class_thresholds().size());
  EXPECT_GT(cm[0].ap_at[0], 0.8);  // AP@0.10: every window that sees the square labels it
  const QTableWidget* t = panel->class_table();
  ASSERT_EQ(t->rowCount(), 1);
  ASSERT_EQ(t->columnCount(), 7);  // class, five thresholds, COCO AP
  EXPECT_EQ(t->horizontalHeaderItem(1)->text(), "AP@0.1");
  EXPECT_EQ(t->item(0, 0)->text(), "ball");
  EXPECT_EQ(t->item(0, 1)->text(), QString::number(cm[0].ap_at[0], 'f', 3));
  // At the playhead, the RGB view draws the classified proposal with its label.
  w.timeline()->seek(100000);
  QCoreApplication::processEvents();
  const auto& overlay = w.views()->detection_overlay();
  ASSERT_TRUE(overlay.has_value());
  ASSERT_FALSE(overlay->rgb_classified.empty());
  EXPECT_TRUE(overlay->rgb_classified[0].label.startsWith("ball ")) << overlay->rgb_classified[0].label.toStdString();
  EXPECT_TRUE(overlay->rgb_classified[0].rect.intersects(QRectF(59, 120, 20, 20)));  // the square at 100 ms
  auto* rgb = w.findChild<widgets::ImageView*>("FrameImage");
  ASSERT_NE(rgb, nullptr);
  bool drawn = false;
  for (const auto& b : rgb->boxes()) drawn = drawn || b.label.startsWith("ball ");
  EXPECT_TRUE(drawn);
}

}  // namespace
}  // namespace saccade::app
