// The live path's latency: a 1280x720 stream at 20 M events/s, sent at real
// pace by the replay server (serve's engine, AEDAT 4.0 over loopback) into the
// workstation's Live mode, drawn offscreen. Per decoded piece of the stream:
// arrival to the event view's next paint, and arrival to the first TTC
// estimate on screen whose window reaches it (ettc at the playhead, a fixed
// box, 50 k events per estimate). Next to the 60 Hz frame period and a memcpy
// of one millisecond of the stream.
#include <benchmark/benchmark.h>

#include <QCoreApplication>
#include <QDockWidget>
#include <QElapsedTimer>
#include <algorithm>
#include <thread>
#include <cstring>

#include "app/gui/live_controller.h"
#include "app/gui/main_window.h"
#include "app/gui/ttc_panel.h"
#include "engine/core/event_buffer.h"
#include "engine/live/replay_server.h"
#include "engine/ttc/ttc_runner.h"
#include "tests/bench/gui_app.h"
#include "tests/support/generators.h"

namespace saccade {
namespace {

constexpr int kW = 1280, kH = 720;
constexpr int64_t kSpanUs = 3'000'000;
constexpr size_t kEvents = 60'000'000;  // 20 M events/s

const io::Recording& Stream() {
  static const std::unique_ptr<io::Recording> rec = [] {
    auto r = std::make_unique<io::Recording>();
    r->events = std::move(EventBuffer::FromVector(test::RandomEvents(kEvents, kW, kH, 0, kSpanUs, 21))).value();
    r->info.width = kW;
    r->info.height = kH;
    r->info.event_count = kEvents;
    r->info.t_first_us = r->events.span().front().t_us;
    r->info.t_last_us = r->events.span().back().t_us;
    return r;
  }();
  return *rec;
}

// Runs the event loop for `ms`, or until `done` holds.
template <class F>
bool Spin(int ms, F done) {
  QElapsedTimer t;
  t.start();
  while (t.elapsed() < ms) {
    if (done()) return true;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

void BM_LiveMemcpyOf1ms(benchmark::State& state) {
  const EventSpan ms = Stream().events.slice(1'000'000, 1'001'000);
  std::vector<Event> dst(ms.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), ms.data(), ms.size() * sizeof(Event));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * ms.size() * sizeof(Event)));
  state.counters["events"] = static_cast<double>(ms.size());
}
BENCHMARK(BM_LiveMemcpyOf1ms)->Unit(benchmark::kMicrosecond);

void BM_LiveLatency20MEventsPerS(benchmark::State& state) {
  bench::App();
  const io::Recording& rec = Stream();
  for (auto _ : state) {
    live::ServeOptions so;
    so.speed = 1.0;
    so.preencode = true;  // the sender's encoding is not the workstation's work
    auto server = live::ReplayServer::Start(rec, so);
    if (!server.ok()) {
      state.SkipWithError(server.status().message().c_str());
      return;
    }
    app::MainWindow w;
    w.set_interactive(false);
    w.resize(1600, 1000);
    w.dock("SpaceTimeDock")->hide();  // the 3-D view is throttled apart; offscreen it would be software GL
    w.show();
    w.ttc_panel()->set_method(ttc::TtcMethod::kEttc);
    w.ttc_panel()->set_fixed_box(480, 200, 800, 520);
    w.ttc_panel()->set_events_per_estimate(50000);
    w.ttc_panel()->set_at_playhead(true);
    w.open_path(QString::fromStdString((*server)->url()));
    if (!Spin(20000, [&] { return w.live()->sequence() != nullptr; })) {
      state.SkipWithError("no events arrived");
      return;
    }
    Spin(300, [] { return false; });  // past the first load
    w.live()->clear_latency();
    Spin(2000, [] { return false; });
    const auto lat = w.live()->latency();
    const io::SourceInfo got = w.live()->source()->status().info;
    const double rate = got.event_count / std::max(1e-6, (got.t_last_us - got.t_first_us) * 1e-6);
    w.live()->stop();
    state.counters["drawn_median_ms"] = Quantile(lat.drawn_ms, 0.5);
    state.counters["drawn_p99_ms"] = Quantile(lat.drawn_ms, 0.99);
    state.counters["ttc_median_ms"] = Quantile(lat.ttc_ms, 0.5);
    state.counters["ttc_p99_ms"] = Quantile(lat.ttc_ms, 0.99);
    state.counters["pieces"] = static_cast<double>(lat.drawn_ms.size());
    state.counters["frame_period_ms"] = 1000.0 / 60;
    state.counters["stream_Mev_s"] = rate * 1e-6;
  }
}
BENCHMARK(BM_LiveLatency20MEventsPerS)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace saccade
