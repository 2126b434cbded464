// Runs the real `saccade` binary with the automation flags, as scripts/demo does.
#include <gtest/gtest.h>

#include <QImage>
#include <filesystem>

#include "tests/app/image_checks.h"
#include "tests/support/run_process.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

TEST(ScreenshotE2ETest, ScreenshotAndQuitWritesANonBlankPng) {
  const std::string png = test::ScratchDir("") + "/main.png";
  const auto r = test::RunProcess({SACCADE_GUI_PATH, "--screenshot", png, "--quit", "--size", "1280x800"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("screenshot written to"), std::string::npos) << r.out;
  QImage img(QString::fromStdString(png));
  ASSERT_FALSE(img.isNull()) << "cannot read " << png;
  EXPECT_EQ(img.size(), QSize(1280, 800));
  EXPECT_GT(test::DistinctColours(img), 50);
}

TEST(ScreenshotE2ETest, BadFlagsAreUsageErrors) {
  const auto mode = test::RunProcess({SACCADE_GUI_PATH, "--mode", "juggle", "--quit"});
  EXPECT_EQ(mode.exit_code, 2);
  EXPECT_NE(mode.err.find("juggle"), std::string::npos) << mode.err;
  const auto at = test::RunProcess({SACCADE_GUI_PATH, "--at", "soon", "--quit"});
  EXPECT_EQ(at.exit_code, 2);
}

TEST(ScreenshotE2ETest, UnwritableScreenshotPathFails) {
  const auto r = test::RunProcess({SACCADE_GUI_PATH, "--screenshot", "/proc/no/such/dir/x.png", "--quit"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("screenshot failed"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace saccade
