// Text event files in the workstation: a headerless x,y,p,t export opens without
// options; a file whose columns its values do not settle gets the import dialog,
// whose choice is remembered for the file and kept by the session.
#include "app/gui/text_import_dialog.h"

#include <gtest/gtest.h>

#include <QComboBox>
#include <QSignalSpy>
#include <cstdio>
#include <fstream>

#include "app/gui/main_window.h"
#include "app/gui/sequence_views.h"
#include "app/gui/session_controller.h"
#include "engine/session/session_file.h"
#include "tests/support/test_data.h"

namespace saccade::app {
namespace {

bool Open(MainWindow& w, const std::string& path) {
  w.show();
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(QString::fromStdString(path));
  return ready.wait(30000) && ready[0][0].toBool();
}

TEST(TextImportTest, AHeaderlessFloatExportOpensWithoutOptions) {
  const std::string path = test::ScratchDir("text_import") + "/export.csv";
  {
    std::ofstream f(path);
    double t = 134811951.0;
    for (int i = 0; i < 2000; ++i) {
      t += (i * 7) % 29;
      char line[96];
      std::snprintf(line, sizeof line, "%.3f,%.3f,%.1f,%.1f\n", 0.25 + (i * 37) % 340, 0.5 + (i * 11) % 250,
                    i % 3 ? 0.0 : 1.0, t);
      f << line;
    }
  }
  MainWindow w;  // interactive: a dialog here would hang the test, so it must not appear
  ASSERT_TRUE(Open(w, path));
  const auto& seq = w.views()->sequence();
  ASSERT_TRUE(seq && seq->events);
  EXPECT_EQ(seq->events->events.size(), 2000u);
  EXPECT_EQ(seq->events->info.metadata.at("columns"), "x,y,p,t");
  EXPECT_EQ(seq->events->events.span()[0].t_us, 134811951);
}

TEST(TextImportTest, TheDialogAsksWhenTheGuessIsNotCertainAndItsChoiceIsKept) {
  const std::string dir = test::ScratchDir("text_import_dialog");
  const std::string path = dir + "/ambiguous.csv";
  // Columns 1 and 4 never decrease and columns 2 and 3 take two values: which is which?
  std::ofstream(path) << "1,0,1,100\n2,1,0,100\n3,1,1,100\n4,0,0,200\n";
  auto preview = io::PreviewTextFile(path, io::ReadOptions());
  ASSERT_TRUE(preview.ok());
  ASSERT_FALSE(preview->guess.certain);
  TextImportDialog d(QString::fromStdString(path), *preview, io::ReadOptions());
  EXPECT_TRUE(d.problem().isEmpty());  // it starts from the guess
  d.column(0)->setCurrentIndex(3);     // p
  d.column(1)->setCurrentIndex(3);     // p again: not a complete choice
  EXPECT_TRUE(d.problem().contains("p (polarity) chosen twice")) << d.problem().toStdString();
  d.column(0)->setCurrentIndex(1);  // x
  d.column(1)->setCurrentIndex(2);  // y
  d.column(2)->setCurrentIndex(3);  // p
  d.column(3)->setCurrentIndex(0);  // t
  EXPECT_TRUE(d.problem().isEmpty()) << d.problem().toStdString();
  const io::ReadOptions chosen = d.options();
  EXPECT_EQ(chosen.columns, "x,y,p,t");

  // Remembered for the file: the next open takes it without asking.
  RememberReadOptions(QString::fromStdString(path), chosen);
  const auto again = ReadOptionsToOpen(QString::fromStdString(path), /*interactive=*/true, nullptr);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->columns, "x,y,p,t");
  MainWindow w;
  ASSERT_TRUE(Open(w, path));
  const auto& seq = w.views()->sequence();
  ASSERT_TRUE(seq && seq->events);
  EXPECT_EQ(seq->events->info.metadata.at("columns"), "x,y,p,t");
  EXPECT_EQ(seq->events->events.span()[3].t_us, 200);
  // The session saved for it keeps the choice.
  ASSERT_TRUE(w.session()->save_as(QString::fromStdString(dir + "/s.saccade")).ok());
  auto s = ReadSessionFile(dir + "/s.saccade");
  ASSERT_TRUE(s.ok());
  ASSERT_EQ(s->read_options.count("events"), 1u);
  EXPECT_EQ(s->read_options.at("events").at("columns"), "x,y,p,t");
  RememberReadOptions(QString::fromStdString(path), io::ReadOptions());  // forget
  EXPECT_EQ(ReadOptionsToOpen(QString::fromStdString(path), false, nullptr)->columns, "");
}

}  // namespace
}  // namespace saccade::app
