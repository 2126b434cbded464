// Runs the real `saccade` binary with the automation flags, as scripts/demo does.
#include <gtest/gtest.h>

#include <QImage>
#include <filesystem>
#include <fstream>

#include "tests/app/image_checks.h"
#include "tests/support/run_process.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

// With no arguments the workstation opens on the built-in demo (generated into
// the cache on first use): events, the RGB frame and the ground-truth boxes show.
TEST(ScreenshotE2ETest, NoArgumentsOpensTheDemoAndScreenshotShowsIt) {
  const std::string png = test::ScratchDir("") + "/main.png";
  const auto r = test::RunProcess({SACCADE_GUI_PATH, "--screenshot", png, "--quit", "--size", "1280x800"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("screenshot written to"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("forward-collision demo"), std::string::npos) << r.err;
  QImage img(QString::fromStdString(png));
  ASSERT_FALSE(img.isNull()) << "cannot read " << png;
  EXPECT_EQ(img.size(), QSize(1280, 800));
  EXPECT_GT(test::DistinctColours(img), 200);
  // ON events are white and OFF events blue (Metavision's dark palette) in the event view,
  // the left half of the central area; the lead car's box is drawn in track 1's green.
  const QRect event_view(img.width() * 15 / 100, img.height() / 10, img.width() * 30 / 100, img.height() / 2);
  EXPECT_GT(test::FractionNear(img, QColor(255, 255, 255), 10, event_view), 0.0003);
  EXPECT_GT(test::FractionNear(img, QColor(64, 126, 200), 10, event_view), 0.0002);
  EXPECT_GT(test::FractionNear(img, QColor(120, 220, 108), 30, img.rect()), 0.0005);
}

TEST(ScreenshotE2ETest, OpensARecordingGivenOnTheCommandLine) {
  const std::string png = test::ScratchDir("") + "/dat.png";
  const auto r = test::RunProcess(
      {SACCADE_GUI_PATH, test::RealData("sample_ncars.dat"), "--at", "50000", "--screenshot", png, "--quit"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2009 events"), std::string::npos) << r.err;
  QImage img(QString::fromStdString(png));
  ASSERT_FALSE(img.isNull());
}

TEST(ScreenshotE2ETest, UnreadableInputFailsWithTheReason) {
  const std::string bad = test::ScratchDir("") + "/bad.raw";
  // A TIME_HIGH word, then a word of a type EVT 2.0 does not define.
  { std::ofstream(bad, std::ios::binary) << "% evt 2.0\n" << std::string("\x00\x00\x00\x80\x00\x00\x00\x30", 8); }
  const auto r = test::RunProcess({SACCADE_GUI_PATH, bad, "--quit"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.raw"), std::string::npos) << r.err;
}

TEST(ScreenshotE2ETest, BadFlagsAreUsageErrors) {
  const auto mode = test::RunProcess({SACCADE_GUI_PATH, "--mode", "juggle", "--quit"});
  EXPECT_EQ(mode.exit_code, 2);
  EXPECT_NE(mode.err.find("juggle"), std::string::npos) << mode.err;
  const auto at = test::RunProcess({SACCADE_GUI_PATH, "--at", "soon", "--quit"});
  EXPECT_EQ(at.exit_code, 2);
  const auto rep = test::RunProcess({SACCADE_GUI_PATH, "--representation", "sepia", "--quit"});
  EXPECT_EQ(rep.exit_code, 2);
  EXPECT_NE(rep.err.find("'sepia' is not one of polarity, count, time-surface, mreq"), std::string::npos) << rep.err;
}

// --ttc estimates at the playhead before the screenshot; on 2009 events the
// estimate cannot be made, and the text says why instead of giving numbers.
TEST(ScreenshotE2ETest, TtcAtThePlayheadSaysWhyThereIsNoEstimate) {
  const std::string png = test::ScratchDir("") + "/ttc.png";
  const auto r = test::RunProcess({SACCADE_GUI_PATH, test::RealData("sample_ncars.dat"), "--at", "90000", "--ttc",
                                   "ettc", "--screenshot", png, "--quit", "--size", "1280x800"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("saccade: ttc: No estimate"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("needed"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("TTC -"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("screenshot written to"), std::string::npos) << r.out;
  const auto bad = test::RunProcess({SACCADE_GUI_PATH, "--ttc", "magic", "--quit"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("'magic'"), std::string::npos) << bad.err;
}

TEST(ScreenshotE2ETest, UnwritableScreenshotPathFails) {
  const auto r = test::RunProcess({SACCADE_GUI_PATH, "--screenshot", "/proc/no/such/dir/x.png", "--quit"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("screenshot failed"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace saccade
