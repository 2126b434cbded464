// Live mode: a RAW file another process appends to, followed by the workstation
// (the timeline grows, the playhead stays on the newest data, scrubbing back
// leaves Live mode and Back to live returns; the finished file's cache equals a
// cold open), and the forward-collision demo served over TCP at real pace
// (the live TTC plot keeps up, the event loop stays under 50 ms).
#include <gtest/gtest.h>

#include <QDockWidget>
#include <QElapsedTimer>
#include <QLabel>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTest>
#include <QTimer>
#include <QToolButton>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <vector>

#include "app/gui/live_controller.h"
#include "app/gui/main_window.h"
#include "app/gui/sequence_views.h"
#include "app/gui/timeline_controller.h"
#include "app/gui/ttc_panel.h"
#include "engine/core/process.h"
#include "engine/io/native_cache.h"
#include "engine/io/open.h"
#include "engine/io/writers.h"
#include "engine/live/replay_server.h"
#include "engine/session/open_input.h"
#include "engine/sim/scenario.h"
#include "engine/ttc/ttc_runner.h"
#include "tests/support/generators.h"
#include "tests/support/stream_server.h"
#include "tests/support/test_data.h"

namespace saccade::app {
namespace {

// Waits (processing events) until `done` holds, at most `ms`.
template <class F>
bool WaitFor(F done, int ms) {
  QElapsedTimer t;
  t.start();
  while (!done()) {
    if (t.elapsed() > ms) return false;
    QTest::qWait(10);
  }
  return true;
}

// The gaps between the ticks of a 10 ms timer while `ms` pass (the event loop's
// latency), longest first.
std::vector<qint64> LoopGaps(int ms) {
  QElapsedTimer clock;
  clock.start();
  qint64 last = -1;
  std::vector<qint64> gaps;
  QTimer probe;
  probe.setInterval(10);
  QObject::connect(&probe, &QTimer::timeout, [&] {
    const qint64 now = clock.elapsed();
    if (last >= 0) gaps.push_back(now - last);
    last = now;
  });
  probe.start();
  QTest::qWait(ms);
  std::sort(gaps.begin(), gaps.end(), std::greater<>());
  if (gaps.empty()) gaps.push_back(ms);  // not one tick: the loop was held throughout
  return gaps;
}
// The longest of them.
qint64 LongestGap(int ms) { return LoopGaps(ms).front(); }

// A non-interactive window at 1280x800, shown, with the 3-D dock closed:
// llvmpipe's software rendering is the test machine's, not the workstation's.
bool ShowForLive(MainWindow& w) {
  w.set_interactive(false);
  w.resize(1280, 800);
  w.dock("SpaceTimeDock")->hide();
  w.show();
  return QTest::qWaitForWindowExposed(&w);
}

TEST(LiveTest, FollowsARawFileWhileAnotherProcessAppendsToIt) {
  const std::string dir = test::ScratchDir("live_follow");
  const std::string src = dir + "/source.raw", grow = dir + "/growing.raw", cache = dir + "/cache";
  std::filesystem::remove(grow);
  std::filesystem::remove_all(cache);
  {
    auto events = EventBuffer::FromVector(test::RandomEvents(400'000, 640, 480, 1'000'000, 3'000'000, 5));
    ASSERT_TRUE(events.ok());
    io::WriteInput in;
    in.events = events->span();
    in.width = 640;
    in.height = 480;
    ASSERT_TRUE(io::WriteEvt2(src, in).ok());
  }
  // Another process appends the file in pieces of 60 kB (cutting words and the
  // header), one every 80 ms: about 2 s of writing.
  const std::string script = "i=0; while dd if='" + src + "' bs=60000 skip=$i count=1 status=none >> '" + grow +
                             "' && [ $(stat -c %s '" + grow + "') -lt $(stat -c %s '" + src +
                             "') ]; do i=$((i+1)); sleep 0.08; done";
  { std::FILE* f = std::fopen(grow.c_str(), "wb"); std::fclose(f); }
  auto writer = Spawn({"/bin/sh", "-c", script}, "", "");
  ASSERT_TRUE(writer.ok()) << writer.status().message();

  MainWindow w;
  ASSERT_TRUE(ShowForLive(w));
  QSignalSpy ready(&w, &MainWindow::ready);
  live::LiveOptions o;
  o.cache_dir = cache;
  o.idle_finish_s = 1.0;
  ASSERT_TRUE(w.live()->start(QString::fromStdString(grow), o).ok());
  ASSERT_TRUE(ready.wait(20000) && ready[0][0].toBool());
  TimelineController* tl = w.timeline();
  EXPECT_TRUE(tl->live());
  EXPECT_TRUE(tl->live_available());
  auto* live_button = w.findChild<QToolButton*>("LiveButton");
  ASSERT_NE(live_button, nullptr);
  EXPECT_TRUE(live_button->isVisible());

  // The timeline grows and Live mode shows the newest events.
  std::vector<qint64> ends{tl->range().end_us};
  ASSERT_TRUE(WaitFor([&] {
    if (tl->range().end_us != ends.back()) ends.push_back(tl->range().end_us);
    return ends.size() >= 4;
  }, 20000));
  EXPECT_TRUE(std::is_sorted(ends.begin(), ends.end()));
  EXPECT_EQ(tl->time(), tl->range().end_us);
  EXPECT_EQ(w.views()->time_us(), tl->range().end_us);
  const qint64 newest = w.live()->sequence()->events->events.span().back().t_us;
  EXPECT_LE(tl->range().end_us, newest);

  // Scrubbing back leaves Live mode; the playhead stays where it was put while the file grows.
  const qint64 back_to = (tl->range().begin_us + tl->range().end_us) / 2;
  tl->seek(back_to);
  EXPECT_FALSE(tl->live());
  EXPECT_EQ(live_button->text(), QString("Back to live"));
  const qint64 end_before = tl->range().end_us;
  ASSERT_TRUE(WaitFor([&] { return tl->range().end_us > end_before; }, 20000));
  EXPECT_EQ(tl->time(), back_to);
  // Back to live (the button) returns to the newest data.
  live_button->click();
  EXPECT_TRUE(tl->live());
  EXPECT_EQ(tl->time(), tl->range().end_us);

  // The writer stops; the file is finished after a second without growth.
  ASSERT_EQ(Wait(*writer).code, 0);
  ASSERT_TRUE(WaitFor([&] { return !w.live()->source() || w.live()->source()->done(); }, 20000));
  ASSERT_TRUE(WaitFor([&] { return !tl->live_available(); }, 5000));
  const live::LiveStatus st = w.live()->source()->status();
  EXPECT_EQ(st.state, live::LiveState::kFinished);
  ASSERT_FALSE(st.cache_path.empty());

  // The cache written while the file grew equals a cold open of the finished file.
  io::OpenOptions cold;
  cold.use_cache = false;
  auto fresh = io::OpenRecording(grow, cold);
  ASSERT_TRUE(fresh.ok()) << fresh.status().message();
  auto cached = io::MapCache(st.cache_path, nullptr);
  ASSERT_TRUE(cached.ok()) << cached.status().message();
  const EventSpan a = (*fresh)->events.span(), b = (*cached)->events.span();
  ASSERT_EQ(a.size(), 400'000u);
  ASSERT_EQ(b.size(), a.size());
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
  EXPECT_EQ((*cached)->info.width, 640);
  EXPECT_EQ((*cached)->info.t_first_us, (*fresh)->info.t_first_us);
  EXPECT_EQ((*cached)->info.t_last_us, (*fresh)->info.t_last_us);
  EXPECT_EQ((*cached)->info.on_events, (*fresh)->info.on_events);
  const MsIndexView ia = (*fresh)->events.index(), ib = (*cached)->events.index();
  ASSERT_EQ(ia.bins, ib.bins);
  EXPECT_TRUE(std::equal(ia.first, ia.first + ia.bins, ib.first));
  // ... and is the one a normal open of the file now finds.
  io::OpenOptions with_cache;
  with_cache.cache_dir = cache;
  auto reopened = io::OpenRecording(grow, with_cache);
  ASSERT_TRUE(reopened.ok());
  EXPECT_TRUE((*reopened)->from_cache);
  // What the live view holds is the whole file too.
  EXPECT_EQ(w.live()->sequence()->events->events.size(), a.size());
}

// The forward-collision demo (2 s), generated once into the cache folder.
std::string ForwardCollisionDemo() {
  const std::string dir = io::DefaultCacheDir() + "/demo/test-forward-collision-2s";
  sim::ScenarioParams p;
  p.duration_s = 2.0;
  const Status st = sim::GenerateOnce(*sim::FindScenario("forward-collision"), p, dir, Progress());
  return st.ok() ? dir + "/session.saccade" : std::string();
}

TEST(LiveTest, ServedForwardCollisionKeepsTheLiveTtcPlotAndTheEventLoopUpToDate) {
  const std::string session = ForwardCollisionDemo();
  ASSERT_FALSE(session.empty());
  auto rec = OpenEventInput(session, io::OpenOptions());
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  live::ServeOptions so;
  so.speed = 1.0;
  auto server = live::ReplayServer::Start(**rec, so);
  ASSERT_TRUE(server.ok()) << server.status().message();

  MainWindow w;
  ASSERT_TRUE(ShowForLive(w));
  // The TTC of the car ahead at the playhead, continuously (its box in the event camera).
  w.ttc_panel()->set_method(ttc::TtcMethod::kEttc);
  w.ttc_panel()->set_fixed_box(96, 97, 350, 251);
  w.ttc_panel()->set_events_per_estimate(50000);
  w.ttc_panel()->set_at_playhead(true);
  QSignalSpy ready(&w, &MainWindow::ready);
  w.open_path(QString::fromStdString((*server)->url()));
  ASSERT_TRUE(ready.wait(20000) && ready[0][0].toBool());
  EXPECT_TRUE(w.timeline()->live());
  EXPECT_TRUE(w.ttc_panel()->live());

  // 1.6 s of the stream at real pace: the event loop's longest gap (a 10 ms timer).
  w.live()->clear_latency();
  // One tick late by a few ms is the guest's scheduler (seen: 55 ms once on a slow
  // CI machine, 23-31 ms otherwise); the GUI thread doing the stream's work would
  // hold it at every batch. So: no two gaps of 50 ms or more, and none of 100 ms.
  const std::vector<qint64> gaps = LoopGaps(1600);
  std::printf("live: longest event-loop gaps %lld, %lld ms (of %zu)\n", static_cast<long long>(gaps[0]),
              static_cast<long long>(gaps.size() > 1 ? gaps[1] : 0), gaps.size());
  EXPECT_LT(gaps[0], 100);
  ASSERT_GE(gaps.size(), 2u);
  EXPECT_LT(gaps[1], 50);
  // The live TTC series: an estimate at least every 100 ms of data.
  const std::vector<qint64> t = w.ttc_panel()->live_times();
  ASSERT_GE(t.size(), 8u);
  qint64 widest = 0;
  for (size_t i = 1; i < t.size(); ++i) widest = std::max(widest, t[i] - t[i - 1]);
  std::printf("live: %zu TTC estimates, widest spacing %lld us of data\n", t.size(), static_cast<long long>(widest));
  EXPECT_LE(widest, 100'000);
  // The status bar says it is live; the latency was measured.
  auto* state = w.findChild<QLabel*>("LiveState");
  ASSERT_NE(state, nullptr);
  EXPECT_TRUE(state->text().startsWith("LIVE")) << state->text().toStdString();
  EXPECT_FALSE(w.live()->latency().drawn_ms.empty());
  EXPECT_FALSE(w.live()->latency().ttc_ms.empty());
}

TEST(LiveTest, ABrokenOrGarbledStreamIsReportedAndWhatCameIsKept) {
  const auto stream = test::MakeAedat4TestStream(0, 50000);
  std::string whole;
  for (int k = 0; k < 30; ++k) whole += stream.packets[k];
  const size_t kept = EventBuffer::FromVector(stream.events)->slice(0, 30000).size();
  const std::string half = stream.packets[30].substr(0, stream.packets[30].size() / 2);
  test::ScriptedStreamServer server({{{0, stream.header}, {0, whole}, {400, half}}});
  MainWindow w;
  ASSERT_TRUE(ShowForLive(w));
  QSignalSpy ready(&w, &MainWindow::ready);
  QStringList messages;
  QObject::connect(w.live(), &LiveController::message, [&](const QString& m, bool) { messages << m; });
  // Recorded while viewed (--record): the file holds exactly what was received.
  const std::string recorded = test::ScratchDir("live_record") + "/broken.csv";
  std::filesystem::remove(recorded);
  w.set_record_on_open(QString::fromStdString(recorded));
  w.open_path(QString::fromStdString(server.url()));
  ASSERT_TRUE(ready.wait(10000) && ready[0][0].toBool());
  EXPECT_LT(LongestGap(1500), 100);  // through the break and the reconnection attempts
  const QString all = messages.join("\n");
  EXPECT_TRUE(all.contains("ended inside a record")) << all.toStdString();
  EXPECT_EQ(w.live()->sequence()->events->events.size(), kept);
  ASSERT_TRUE(w.live()->recording());
  auto written = w.live()->stop_recording();
  ASSERT_TRUE(written.ok()) << written.status().message();
  EXPECT_EQ(*written, kept);
  io::OpenOptions cold;
  cold.use_cache = false;
  cold.read.width = cold.read.height = 64;
  auto back = io::OpenRecording(recorded, cold);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ((*back)->events.size(), kept);
  EXPECT_TRUE(std::equal(stream.events.begin(), stream.events.begin() + static_cast<ptrdiff_t>(kept),
                         (*back)->events.span().begin()));
  EXPECT_TRUE(w.statusBar()->currentMessage().contains("ended inside a record"))
      << w.statusBar()->currentMessage().toStdString();

  // Garbage from the start: said in the status bar, and the window goes on.
  test::ScriptedStreamServer garbage({{{0, std::string(64, '\x07') + "garbage"}}});
  messages.clear();
  w.open_path(QString::fromStdString(garbage.url()));
  EXPECT_LT(LongestGap(800), 100);
  EXPECT_TRUE(messages.join("\n").contains("none of RAW")) << messages.join("\n").toStdString();
  EXPECT_TRUE(w.statusBar()->currentMessage().contains("none of RAW")) << w.statusBar()->currentMessage().toStdString();
  w.live()->stop();
}

}  // namespace
}  // namespace saccade::app
