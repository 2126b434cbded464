// Core benchmarks: slicing against the physical reference, a memcpy of the
// same bytes, which every later throughput figure is compared with.
#include <benchmark/benchmark.h>

#include <cstring>
#include <random>
#include <vector>

#include "engine/core/event_buffer.h"
#include "tests/support/generators.h"

namespace saccade {
namespace {

// 10 s at 20 M events/s would be 200 M events; 20 M events over 1 s has the same density.
const EventBuffer& Recording() {
  static const EventBuffer b = [] {
    auto r = EventBuffer::FromVector(test::RandomEvents(20'000'000, 1280, 720, 0, 1'000'000, 99));
    return std::move(r).value();
  }();
  return b;
}

void BM_EventSpanSlice33ms(benchmark::State& state) {
  const EventBuffer& b = Recording();
  const bool indexed = state.range(0) != 0;
  const EventSpan span = indexed ? b.span() : EventSpan(b.data(), b.size());
  std::mt19937 rng(1);
  std::uniform_int_distribution<int64_t> start(0, 1'000'000 - 33'333);
  size_t total = 0;
  for (auto _ : state) {
    const int64_t t0 = start(rng);
    const EventSpan s = span.slice(t0, t0 + 33'333);
    benchmark::DoNotOptimize(s.data());
    total += s.size();
  }
  state.counters["events_per_slice"] = benchmark::Counter(static_cast<double>(total) / state.iterations());
  state.SetLabel(indexed ? "per-ms index" : "binary search");
}
BENCHMARK(BM_EventSpanSlice33ms)->Arg(1)->Arg(0);

// The physical reference: copying the bytes of a 33 ms window (about 660 k events).
void BM_MemcpyOf33msWindow(benchmark::State& state) {
  const EventBuffer& b = Recording();
  const EventSpan s = b.slice(100'000, 133'333);
  std::vector<Event> dst(s.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), s.data(), s.size() * sizeof(Event));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * s.size() * sizeof(Event));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * s.size());
}
BENCHMARK(BM_MemcpyOf33msWindow);

void BM_EventBufferAppend(benchmark::State& state) {
  const auto ev = test::RandomEvents(1'000'000, 1280, 720, 0, 50'000, 3);
  for (auto _ : state) {
    EventBuffer b;
    b.reserve(ev.size());
    benchmark::DoNotOptimize(b.append(ev.data(), ev.size()).ok());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * ev.size());
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * ev.size() * sizeof(Event));
}
BENCHMARK(BM_EventBufferAppend)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace saccade
