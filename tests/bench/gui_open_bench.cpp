// Workstation benchmarks on the 100 M event recording (5 s of 1280x720 at
// 20 M events/s, 1.6 GB native cache): the time from File > Open of the cached
// recording to its first frame drawn, and the memory the process holds while the
// playhead scrubs the whole recording, next to the cache file's size (the events
// are mapped, not copied: the target is under 1.2x the file).
#include <benchmark/benchmark.h>

#include <QEventLoop>
#include <QTimer>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/gui/main_window.h"
#include "app/gui/timeline_controller.h"
#include "engine/io/open.h"
#include "tests/bench/bench_files.h"
#include "tests/bench/gui_app.h"
#include "widgets/image_view.h"

namespace saccade {
namespace {

namespace fs = std::filesystem;

// The cache folder of these benchmarks, filled by one first open (not timed).
const std::string& CacheDir() {
  static const std::string dir = [] {
    const std::string d = bench::TempDir() + "/cache-gui";
    io::OpenOptions o;
    o.cache_dir = d;
    auto r = io::OpenRecording(bench::BigRaw(), o);
    return r.ok() ? d : std::string();
  }();
  return dir;
}

uint64_t CacheBytes() {
  uint64_t n = 0;
  for (const auto& e : fs::directory_iterator(CacheDir()))
    if (e.is_regular_file()) n += e.file_size();
  return n;
}

// Resident memory of this process from /proc/self/status (bytes): all, anonymous, file-backed.
struct Rss {
  double total = 0, anon = 0, file = 0;
};
Rss ReadRss() {
  std::ifstream f("/proc/self/status");
  std::string key;
  Rss r;
  double kb = 0;
  while (f >> key) {
    if (key == "VmRSS:" && f >> kb) r.total = kb * 1024;
    else if (key == "RssAnon:" && f >> kb) r.anon = kb * 1024;
    else if (key == "RssFile:" && f >> kb) r.file = kb * 1024;
  }
  return r;
}

// Opens the recording in `w` and returns once the event view holds its first frame (false on failure).
bool OpenToFirstFrame(app::MainWindow& w, widgets::ImageView* view) {
  bool ok = false;
  QEventLoop loop;
  const auto c = QObject::connect(&w, &app::MainWindow::ready, &loop, [&](bool good) {
    ok = good;
    loop.quit();
  });
  QTimer::singleShot(120000, &loop, &QEventLoop::quit);
  w.open_path(QString::fromStdString(bench::BigRaw()));
  loop.exec();
  QObject::disconnect(c);
  if (!ok || view->image().isNull()) return false;
  view->grab();  // the first frame painted
  return true;
}

void BM_GuiOpenCached100MToFirstFrame(benchmark::State& state) {
  bench::App();
  if (CacheDir().empty()) return state.SkipWithError("could not build the cache");
  qputenv("SACCADE_CACHE_DIR", CacheDir().c_str());
  app::MainWindow w;
  w.set_interactive(false);
  w.resize(1400, 900);
  w.show();
  auto* view = w.findChild<widgets::ImageView*>("EventImage");
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!OpenToFirstFrame(w, view)) return state.SkipWithError("open failed");
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["events"] = static_cast<double>(bench::kBigEvents);
  state.counters["cache_MB"] = CacheBytes() / 1e6;
}
BENCHMARK(BM_GuiOpenCached100MToFirstFrame)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(5);

// The playhead steps through the whole recording, 33 ms a step (every event is
// shown once), each step drawn; the counters give the resident memory the process
// gained against the cache file's size.
void BM_GuiScrubMemory100M(benchmark::State& state) {
  bench::App();
  if (CacheDir().empty()) return state.SkipWithError("could not build the cache");
  qputenv("SACCADE_CACHE_DIR", CacheDir().c_str());
  const double cache = static_cast<double>(CacheBytes());
  Rss before, peak;
  size_t steps = 0;
  for (auto _ : state) {
    app::MainWindow w;
    w.set_interactive(false);
    w.resize(1400, 900);
    w.show();
    auto* view = w.findChild<widgets::ImageView*>("EventImage");
    before = ReadRss();
    peak = before;
    if (!OpenToFirstFrame(w, view)) return state.SkipWithError("open failed");
    for (int64_t t = 33'333; t <= bench::kBigSpanUs; t += 33'333, ++steps) {
      w.timeline()->seek(t);
      QApplication::processEvents();
      view->grab();
      const Rss now = ReadRss();
      if (now.total > peak.total) peak = now;
    }
  }
  state.counters["cache_MB"] = cache / 1e6;
  state.counters["rss_gain_MB"] = (peak.total - before.total) / 1e6;
  state.counters["anon_gain_MB"] = (peak.anon - before.anon) / 1e6;
  state.counters["file_gain_MB"] = (peak.file - before.file) / 1e6;
  state.counters["gain_per_cache"] = (peak.total - before.total) / cache;
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_GuiScrubMemory100M)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace saccade
