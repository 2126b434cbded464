// File > Cache settings: the folder's contents against its limit, a limit that
// is stored where `saccade-cli cache limit` stores it, pruning and clearing.
// With SACCADE_GUI_SCREENSHOTS=DIR the dialog is also saved as DIR/cache-settings.png.
#include "app/gui/cache_dialog.h"

#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <cstdlib>
#include <filesystem>

#include "engine/io/cache_dir.h"
#include "engine/io/open.h"
#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade::app {
namespace {

namespace fs = std::filesystem;

// Two recordings opened once each: two caches in `cache`.
void FillCache(const std::string& dir, const std::string& cache) {
  for (int i = 0; i < 2; ++i) {
    const std::string src = dir + "/r" + std::to_string(i) + ".raw";
    test::WriteFile(src, test::RawFile({"evt 2.0", "geometry 640x480"},
                                       test::EncodeEvt2(test::RandomEvents(20000, 640, 480, 0, 1'000'000, 30 + i))));
    io::OpenOptions o;
    o.cache_dir = cache;
    ASSERT_TRUE(io::OpenRecording(src, o).ok());
  }
}

TEST(CacheDialogTest, ShowsTheFolderSetsItsLimitPrunesAndClears) {
  const std::string dir = test::ScratchDir("cache_dialog");
  const std::string cache = dir + "/cache";
  FillCache(dir, cache);
  CacheDialog d(QString::fromStdString(cache));
  d.show();
  EXPECT_TRUE(d.summary()->text().startsWith("2 cache(s)")) << d.summary()->text().toStdString();
  EXPECT_TRUE(d.default_limit()->isChecked());
  EXPECT_FALSE(d.limit_gib()->isEnabled());
  // Every label and button shows its whole text.
  for (QWidget* c : d.findChildren<QWidget*>()) {
    QString shown;
    if (auto* b = qobject_cast<QAbstractButton*>(c)) shown = b->text();
    else if (auto* l = qobject_cast<QLabel*>(c); l && !l->wordWrap()) shown = l->text();
    shown.remove('&');
    if (shown.isEmpty() || !c->isVisible()) continue;
    EXPECT_GE(c->width(), c->fontMetrics().horizontalAdvance(shown)) << shown.toStdString();
  }
  if (const char* shots = std::getenv("SACCADE_GUI_SCREENSHOTS"))
    d.grab().save(QString::fromLocal8Bit(shots) + "/cache-settings.png");

  // A limit below one cache: stored in the folder's settings, and pruning keeps none.
  d.default_limit()->setChecked(false);
  d.limit_gib()->setValue(0.1);  // the smallest the box takes, far above two small caches
  d.apply_limit();
  EXPECT_EQ(io::CacheSizeLimit(cache).origin, "settings");
  EXPECT_NEAR(static_cast<double>(io::CacheSizeLimit(cache).bytes), 0.1 * 1024 * 1024 * 1024, 1.0);
  d.prune();  // both caches fit under 0.1 GiB: nothing to remove
  EXPECT_EQ(io::ListCache(cache)->entries.size(), 2u);
  ASSERT_TRUE(io::SetCacheSizeLimit(cache, 1).ok());  // below one cache (as `saccade-cli cache limit 1`)
  d.refresh();
  d.prune();
  EXPECT_EQ(io::ListCache(cache)->entries.size(), 0u);
  EXPECT_TRUE(d.summary()->text().startsWith("0 cache(s)")) << d.summary()->text().toStdString();

  FillCache(dir, dir + "/cache2");
  CacheDialog d2(QString::fromStdString(dir + "/cache2"));
  d2.clear();
  EXPECT_EQ(io::ListCache(dir + "/cache2")->entries.size(), 0u);
  d2.default_limit()->setChecked(true);
  d2.apply_limit();
  EXPECT_EQ(io::CacheSizeLimit(dir + "/cache2").origin, "default");
}

}  // namespace
}  // namespace saccade::app
