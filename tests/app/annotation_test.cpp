// The Annotate mode scripted through the workstation: a track drawn with the
// mouse and given three keyframes (a move and a resize), its interpolated box
// on the view between them, undo / redo, keyboard actions, CVAT XML export and
// reimport, a malformed import that changes nothing, the journal and saving.
#include "app/gui/annotation_controller.h"

#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QSignalSpy>
#include <QTest>
#include <QTreeWidget>
#include <filesystem>
#include <fstream>

#include "app/gui/annotation_panel.h"
#include "app/gui/annotation_tool.h"
#include "app/gui/main_window.h"
#include "app/gui/timeline_controller.h"
#include "engine/annot/annotation_store.h"
#include "engine/annot/saccade_json.h"
#include "tests/support/detection_scenes.h"
#include "tests/support/test_data.h"
#include "widgets/image_view.h"
#include "widgets/timeline_widget.h"

namespace saccade::app {
namespace {

std::string SquareSession(const std::string& name) {
  test::CrossingSquare sq;
  sq.speed_px_ms = 0.5, sq.t_begin_us = 20000, sq.t_end_us = 190000, sq.duration_us = 200000, sq.seed = 5;
  return test::WriteCrossingSquareSession(test::ScratchDir(name), sq, R"("annotations": "annotations.json")");
}

bool Open(MainWindow& w, const std::string& session) {
  w.set_interactive(false);
  w.resize(1600, 1000);
  w.show();
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(QString::fromStdString(session));
  const bool ok = ready.wait(30000) && ready[0][0].toBool();
  // Shortcuts need the window to be the active one; the views take their size
  // (the RGB view goes when there are no frames) before a drag is placed on them.
  QApplication::setActiveWindow(&w);
  QApplication::processEvents();
  return ok;
}

// A mouse drag on the view from image point a to b.
void Drag(widgets::ImageView* v, QPointF a, QPointF b) {
  const QPoint pa = v->to_widget(a - QPointF(0.5, 0.5)).toPoint(), pb = v->to_widget(b - QPointF(0.5, 0.5)).toPoint();
  QTest::mousePress(v, Qt::LeftButton, Qt::NoModifier, pa);
  QTest::mouseMove(v, (pa + pb) / 2);
  QTest::mouseMove(v, pb);
  QTest::mouseRelease(v, Qt::LeftButton, Qt::NoModifier, pb);
}

// Image pixels per widget pixel: the precision of a mouse edit.
double Px(widgets::ImageView* v) { return v->image_per_widget() + 1e-9; }

void ExpectBox(const annot::Rect& r, double x, double y, double w, double h, double tol) {
  EXPECT_NEAR(r.x, x, tol);
  EXPECT_NEAR(r.y, y, tol);
  EXPECT_NEAR(r.w, w, tol);
  EXPECT_NEAR(r.h, h, tol);
}

TEST(AnnotateModeTest, DrawATrackWithThreeKeyframesUndoRedoAndCvatRoundTrip) {
  MainWindow w;
  const std::string session = SquareSession("annotate_mode");
  ASSERT_TRUE(Open(w, session));
  w.set_mode(Mode::kAnnotate);
  AnnotationController* c = w.annotations();
  AnnotationPanel* panel = w.annotation_panel();
  widgets::ImageView* view = w.annotation_tool("event")->view();
  ASSERT_TRUE(panel->active());
  EXPECT_EQ(c->path().toStdString(), std::filesystem::path(session).parent_path().string() + "/annotations.json");
  ASSERT_TRUE(c->annotations().objects.empty());
  const double tol = Px(view);

  // Keyframe 1: N, then a drag draws the box at the playhead.
  w.timeline()->seek(50000);
  panel->action("draw")->trigger();
  Drag(view, {30, 110}, {70, 150});
  ASSERT_EQ(c->annotations().objects.size(), 1u);
  const int64_t id = c->annotations().objects[0].id;
  EXPECT_EQ(c->selected(), id);
  ExpectBox(c->annotations().objects[0].keyframes[0].box, 30, 110, 40, 40, 2 * tol);
  EXPECT_EQ(c->annotations().objects[0].keyframes[0].t_us, 50000);

  // Keyframe 2: 50 ms later, the box dragged 30 px right.
  w.timeline()->seek(100000);
  const annot::Rect k1 = c->annotations().objects[0].keyframes[0].box;
  Drag(view, {k1.x + 20, k1.y + 20}, {k1.x + 50, k1.y + 20});
  ASSERT_EQ(c->annotations().objects[0].keyframes.size(), 2u);
  const annot::Rect k2 = c->annotations().objects[0].keyframes[1].box;
  ExpectBox(k2, k1.x + 30, k1.y, k1.w, k1.h, 2 * tol);

  // Keyframe 3: the bottom-right handle dragged out by 20 px.
  w.timeline()->seek(150000);
  Drag(view, {k2.x + k2.w, k2.y + k2.h}, {k2.x + k2.w + 20, k2.y + k2.h + 20});
  ASSERT_EQ(c->annotations().objects[0].keyframes.size(), 3u);
  const annot::Rect k3 = c->annotations().objects[0].keyframes[2].box;
  ExpectBox(k3, k2.x, k2.y, k2.w + 20, k2.h + 20, 2 * tol);

  // Between keyframes the box is interpolated, and drawn dashed there.
  w.timeline()->seek(75000);
  QCoreApplication::processEvents();
  auto s = annot::StateAt(c->annotations().objects[0], 75000);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->keyframe);
  ExpectBox(s->box, (k1.x + k2.x) / 2, (k1.y + k2.y) / 2, (k1.w + k2.w) / 2, (k1.h + k2.h) / 2, 1e-9);
  s = annot::StateAt(c->annotations().objects[0], 137500);
  ExpectBox(s->box, k2.x + 0.75 * (k3.x - k2.x), k2.y, k2.w + 0.75 * (k3.w - k2.w), k2.h + 0.75 * (k3.h - k2.h), 1e-9);
  bool dashed = false;
  for (const auto& b : view->boxes())
    if (b.track_id == id && b.dashed) {
      dashed = true;
      EXPECT_NEAR(b.rect.x(), (k1.x + k2.x) / 2, 1e-9);
    }
  EXPECT_TRUE(dashed);
  // The selected track's keyframes are on the timeline.
  EXPECT_EQ(w.findChild<widgets::TimelineWidget*>()->keyframes(), (std::vector<qint64>{50000, 100000, 150000}));

  // Keyboard: K adds a keyframe here, the arrow nudges it, Ctrl+Z takes both back.
  const annot::Object three = c->annotations().objects[0];
  QTest::keyClick(&w, Qt::Key_K);
  EXPECT_EQ(c->annotations().objects[0].keyframes.size(), 4u);
  QTest::keyClick(&w, Qt::Key_Right, Qt::ShiftModifier);
  EXPECT_NEAR(annot::StateAt(c->annotations().objects[0], 75000)->box.x, (k1.x + k2.x) / 2 + 10, 1e-9);
  EXPECT_EQ(w.timeline()->time(), 75000);  // the arrow nudged, it did not step the playhead
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
  EXPECT_EQ(c->annotations().objects[0], three);

  // Undo the three mouse edits, then redo them.
  const annot::Annotations drawn = c->annotations();
  ASSERT_TRUE(c->undo());
  ASSERT_TRUE(c->undo());
  EXPECT_EQ(c->annotations().objects[0].keyframes.size(), 1u);
  ASSERT_TRUE(c->undo());
  EXPECT_TRUE(c->annotations().objects.empty());
  ASSERT_TRUE(c->redo());
  ASSERT_TRUE(c->redo());
  QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  EXPECT_EQ(c->annotations(), drawn);

  // Every edit went to the journal, beside the annotation file.
  c->sync_journal();
  EXPECT_TRUE(annot::HasJournal(c->path().toStdString()));

  // CVAT XML export, then reimport over a changed document.
  const std::string xml = test::ScratchDir("annotate_mode_out") + "/annotations.xml";
  ASSERT_TRUE(c->export_to(QString::fromStdString(xml), annot::Format::kCvatVideo).ok());
  c->select(id);
  ASSERT_TRUE(c->delete_selected());
  EXPECT_TRUE(c->annotations().objects.empty());
  ASSERT_TRUE(c->import_from(QString::fromStdString(xml)).ok());
  EXPECT_EQ(annot::ToJson(c->annotations().objects[0]).dump(), annot::ToJson(drawn.objects[0]).dump());
  // A malformed file is refused and changes nothing.
  const std::string bad = test::ScratchDir("annotate_mode_out") + "/bad.xml";
  std::ofstream(bad) << "<annotations>\n<track id=\"1\" label=\"square\">\n<box frame=\"x\"/>\n</track>\n</annotations>\n";
  const Status st = c->import_from(QString::fromStdString(bad));
  EXPECT_EQ(st.code(), StatusCode::kBadInput);
  EXPECT_NE(st.message().find("bad.xml:3: <box>"), std::string::npos) << st.message();
  EXPECT_EQ(c->annotations().objects, drawn.objects);

  // Ctrl+S saves; the file holds exactly the document, and the journal starts over.
  QTest::keyClick(&w, Qt::Key_S, Qt::ControlModifier);
  auto saved = annot::ReadSaccadeJson(c->path().toStdString());
  ASSERT_TRUE(saved.ok()) << saved.status().ToString();
  EXPECT_EQ(*saved, c->annotations());
  EXPECT_FALSE(c->document().modified());
  EXPECT_FALSE(annot::HasJournal(c->path().toStdString()));
  // The objects list shows the track.
  ASSERT_EQ(panel->objects()->topLevelItemCount(), 1);
  EXPECT_EQ(panel->objects()->topLevelItem(0)->text(3), "track");
  EXPECT_EQ(panel->objects()->topLevelItem(0)->text(4), "3");
  if (const char* shot = std::getenv("SACCADE_ANNOTATION_SCREENSHOT")) {
    w.timeline()->seek(125000);
    c->select(id);
    QCoreApplication::processEvents();
    w.grab().save(shot);
  }
}

TEST(AnnotateModeTest, UnsavedEditsAreRecoveredAtTheNextStart) {
  const std::string session = SquareSession("annotate_recover");
  std::vector<annot::Object> made;
  size_t propagated = 0;
  {
    MainWindow w;
    ASSERT_TRUE(Open(w, session));
    w.set_mode(Mode::kAnnotate);
    AnnotationController* c = w.annotations();
    w.timeline()->seek(60000);
    ASSERT_TRUE(c->add_box("event", {40, 110, 30, 30}));
    w.timeline()->seek(120000);
    ASSERT_TRUE(c->set_box(*c->selected(), {80, 110, 30, 30}));
    ASSERT_TRUE(c->propagate(3));
    made = c->annotations().objects;
    propagated = 0;
    for (int64_t t : c->step_times("event")) propagated += t > 120000 && propagated < 3;
    c->sync_journal();
    // The window goes away without saving (as after a crash, the journal stays).
  }
  MainWindow w;
  ASSERT_TRUE(Open(w, session));
  EXPECT_EQ(w.annotations()->recovered_commands(), 3u);
  EXPECT_EQ(w.annotations()->annotations().objects, made);
  EXPECT_TRUE(w.annotations()->document().modified());
  ASSERT_EQ(made.size(), 1u);
  EXPECT_GE(propagated, 2u);
  EXPECT_EQ(made[0].keyframes.size(), 2 + propagated);  // drawn, moved, and up to three frames 33.3 ms apart
}

// A session from someone else whose annotations entry is an absolute path in another
// folder: opened with consent, its file is read, but nothing is written there (no
// journal at the first edit, no file on Ctrl+S) until the user chooses a place with
// Save as; the dock says so.
TEST(AnnotateModeTest, ASessionEntryOutsideItsFolderIsReadButNeverWritten) {
  const std::string elsewhere = test::ScratchDir("annotate_elsewhere");
  const std::string evil = elsewhere + "/evil.json";
  std::filesystem::remove(evil);
  std::filesystem::remove(evil + ".journal");
  test::CrossingSquare sq;
  sq.speed_px_ms = 0.5, sq.t_begin_us = 20000, sq.t_end_us = 190000, sq.duration_us = 200000, sq.seed = 5;
  const std::string session =
      test::WriteCrossingSquareSession(test::ScratchDir("annotate_outside"), sq, "\"annotations\": \"" + evil + "\"");
  MainWindow w;
  w.set_allow_outside_paths(true);  // the user agreed to read it
  ASSERT_TRUE(Open(w, session));
  w.set_mode(Mode::kAnnotate);
  AnnotationController* c = w.annotations();
  ASSERT_EQ(c->path().toStdString(), evil);
  EXPECT_FALSE(c->may_write());
  EXPECT_TRUE(SaveTargetText(*c).contains("Save as")) << SaveTargetText(*c).toStdString();
  ASSERT_TRUE(c->add_box("event", {10, 10, 20, 20}));
  QTest::qWait(700);  // past the journal's sync
  EXPECT_FALSE(std::filesystem::exists(evil + ".journal"));
  w.annotation_panel()->save();  // Ctrl+S, not interactive: refused, nothing written
  EXPECT_FALSE(std::filesystem::exists(evil));
  EXPECT_FALSE(c->save().ok());
  // Chosen by the user: written there, and the journal follows.
  const std::string chosen = std::filesystem::path(session).parent_path().string() + "/mine.json";
  ASSERT_TRUE(c->save_as(QString::fromStdString(chosen)).ok());
  EXPECT_TRUE(std::filesystem::exists(chosen));
  EXPECT_TRUE(c->may_write());
  EXPECT_TRUE(SaveTargetText(*c).startsWith("Saves to " + QString::fromStdString(chosen)));
  EXPECT_FALSE(std::filesystem::exists(evil));
}

}  // namespace
}  // namespace saccade::app
