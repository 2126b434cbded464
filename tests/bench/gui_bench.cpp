// Workstation benchmarks, drawn offscreen (QT_QPA_PLATFORM=offscreen unless set):
// the event view of a 33 ms window of a 1280x720 recording at 20 M events/s
// (660 k events), and a whole scrub step (slice, event image, GT box overlays,
// the plot cursor, both widgets painted), next to a memcpy of the window's events.
#include <benchmark/benchmark.h>

#include <QApplication>
#include <QImage>
#include <QPainter>
#include <cstring>
#include <memory>
#include <random>

#include "app/gui/sequence_views.h"
#include "tests/bench/gui_app.h"
#include "engine/core/event_buffer.h"
#include "engine/repr/event_frame.h"
#include "engine/session/sequence.h"
#include "tests/support/generators.h"
#include "widgets/image_view.h"
#include "widgets/plot_panel.h"

namespace saccade {
namespace {

constexpr int kW = 1280, kH = 720;
constexpr int64_t kWindowUs = 33'333, kSpanUs = 200'000;

using bench::App;

// 20 M events/s over 0.2 s of a 1280x720 sensor, as a loaded sequence, with
// 20 ground-truth boxes every 10 ms.
std::shared_ptr<Sequence> TheSequence() {
  static const std::shared_ptr<Sequence> seq = [] {
    auto s = std::make_shared<Sequence>();
    s->events = std::make_unique<io::Recording>();
    s->events->events = std::move(EventBuffer::FromVector(test::RandomEvents(4'000'000, kW, kH, 0, kSpanUs, 7))).value();
    s->events->info.width = kW;
    s->events->info.height = kH;
    s->events->info.t_first_us = 0;
    s->events->info.t_last_us = kSpanUs;
    for (int64_t t = 0; t <= kSpanUs; t += 10'000)
      for (int k = 0; k < 20; ++k)
        s->gt_boxes.push_back({t, k, "car", 40.0 + 60 * k, 100.0 + 20 * k, 50, 40, 1.0, "event"});
    return s;
  }();
  return seq;
}

void Label(benchmark::State& state, size_t events) {
  state.counters["events"] = static_cast<double>(events);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * events));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * events * sizeof(Event)));
}

void BM_GuiMemcpyOfWindow(benchmark::State& state) {
  const EventSpan win = TheSequence()->events->events.slice(kSpanUs / 2 - kWindowUs, kSpanUs / 2);
  std::vector<Event> dst(win.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), win.data(), win.size() * sizeof(Event));
    benchmark::ClobberMemory();
  }
  Label(state, win.size());
}
BENCHMARK(BM_GuiMemcpyOfWindow)->Unit(benchmark::kMillisecond);

// Slice, polarity image, QImage, the view painted at the sensor's size.
void BM_EventView33ms1280x720(benchmark::State& state) {
  App();
  const auto seq = TheSequence();
  widgets::ImageView view;
  view.resize(kW, kH);
  QImage target(kW, kH, QImage::Format_ARGB32_Premultiplied);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int64_t> at(kWindowUs, kSpanUs);
  size_t events = 0;
  for (auto _ : state) {
    const int64_t t = at(rng);
    const EventSpan win = seq->events->events.slice(t - kWindowUs, t);
    view.set_image(app::ToQImage(
        repr::DisplayImage(repr::Representation::kPolarity, win, kW, kH, t, kWindowUs, repr::Palette::kDark)));
    QPainter p(&target);
    view.render(&p);
    events += win.size();
  }
  Label(state, events / std::max<size_t>(1, state.iterations()));
}
BENCHMARK(BM_EventView33ms1280x720)->Unit(benchmark::kMillisecond);

// What one playhead move costs the GUI thread: SequenceViews::show (slice, image,
// GT boxes of both cameras, captions), the plot cursor, and painting the event
// view and the plot. The 3-D cloud is throttled apart (60 ms) and not included.
void BM_ScrubStep(benchmark::State& state) {
  App();
  const auto seq = TheSequence();
  widgets::ImageView events, frames;
  events.resize(kW, kH);
  widgets::PlotPanel plots;
  plots.resize(1200, 220);
  for (auto& [title, series] : app::SequencePlots(*seq)) plots.add_plot(title, std::move(series));
  plots.set_visible(0, kSpanUs);
  app::SequenceViews views(&events, &frames, nullptr);
  views.set_sequence(seq);
  views.set_window_us(kWindowUs);
  QImage target(kW, kH, QImage::Format_ARGB32_Premultiplied), plot_target(1200, 220, QImage::Format_ARGB32_Premultiplied);
  std::mt19937 rng(4);
  std::uniform_int_distribution<int64_t> at(kWindowUs, kSpanUs);
  size_t n = 0;
  for (auto _ : state) {
    const int64_t t = at(rng);
    views.show(t);
    plots.set_cursor(t);
    QPainter p(&target);
    events.render(&p);
    QPainter q(&plot_target);
    plots.render(&q);
    n += seq->events->events.slice(t - kWindowUs, t).size();
  }
  state.counters["boxes"] = static_cast<double>(events.boxes().size());
  Label(state, n / std::max<size_t>(1, state.iterations()));
}
BENCHMARK(BM_ScrubStep)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace saccade
