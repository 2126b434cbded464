// The window stays responsive while a recording decodes in the background:
// a timer scrubs the loaded sequence every 10 ms while another, larger file is
// being opened, and the longest gap between its ticks (the event loop's latency)
// must stay under 50 ms. Not run under TSan, whose slowdown is not the GUI's.
#include <gtest/gtest.h>

#include <QDockWidget>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTest>
#include <QTimer>
#include <algorithm>

#include "app/gui/main_window.h"
#include "app/gui/timeline_controller.h"
#include "engine/core/event_buffer.h"
#include "engine/io/writers.h"
#include "tests/support/generators.h"
#include "tests/support/test_data.h"

namespace saccade::app {
namespace {

TEST(ResponsivenessTest, ScrubbingDuringABackgroundDecodeKeepsTheEventLoopUnder50ms) {
  // A recording that takes a while to decode: 8 M events as text (a few hundred ms).
  const std::string csv = test::ScratchDir("responsiveness") + "/big.csv";
  {
    auto events = EventBuffer::FromVector(test::RandomEvents(8'000'000, 640, 480, 0, 3'000'000, 11));
    ASSERT_TRUE(events.ok());
    io::WriteInput in;
    in.events = events->span();
    in.width = 640;
    in.height = 480;
    ASSERT_TRUE(io::WriteCsv(csv, in).ok());
  }
  MainWindow w;
  w.set_interactive(false);
  w.resize(1200, 800);
  // Under Xvfb the 3-D view renders with Mesa's software rasteriser (llvmpipe),
  // which blocks the GUI thread for 100-200 ms per frame: that is the test
  // machine's missing GPU, not the workstation's code, so the view is closed here.
  w.dock("SpaceTimeDock")->hide();
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(QString::fromStdString(test::RealData("sample_ncars.dat")));
  ASSERT_TRUE(ready.wait(20000) && ready[0][0].toBool());

  w.open_path(QString::fromStdString(csv));
  ASSERT_TRUE(w.loading());
  QElapsedTimer clock;
  clock.start();
  qint64 last = 0, worst = 0;
  int ticks = 0, loading_ticks = 0;
  QTimer scrub;
  scrub.setInterval(10);
  QObject::connect(&scrub, &QTimer::timeout, [&] {
    const qint64 now = clock.elapsed();
    if (ticks > 0 && w.loading()) worst = std::max(worst, now - last);
    last = now;
    ++ticks;
    if (w.loading()) ++loading_ticks;
    // Scrub the sequence still shown: each tick moves the playhead and redraws.
    w.timeline()->seek((ticks * 7919) % 99952);
  });
  scrub.start();
  ASSERT_TRUE(ready.wait(60000));
  scrub.stop();
  EXPECT_TRUE(ready.last()[0].toBool());
  EXPECT_GE(loading_ticks, 10) << "the decode ended before the scrubbing could be measured";
  EXPECT_LT(worst, 50) << "the event loop stalled for " << worst << " ms while the file decoded";
}

}  // namespace
}  // namespace saccade::app
