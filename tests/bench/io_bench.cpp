// I/O benchmarks: decode throughput of each format next to a memcpy of the same
// input bytes (the physical reference), and first-open / re-open of a 100 M
// event recording through the native cache.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <random>

#include "engine/io/native_cache.h"
#include "engine/io/open.h"
#include "engine/io/raw_decoders.h"
#include "engine/io/reader.h"
#include "engine/io/writers.h"
#include "tests/bench/bench_files.h"
#include "tests/support/aedat4_writer.h"
#include "tests/support/aedat_legacy_writer.h"
#include "tests/support/event_encoders.h"
#include "tests/support/generators.h"

namespace saccade::io {
namespace {

namespace fs = std::filesystem;

constexpr size_t kEvents = 10'000'000;  // 0.5 s of a 1280x720 sensor at 20 M events/s

class CountingSink final : public DecodeSink {
 public:
  Status on_events(const Event* e, size_t n) override {
    count += n;
    if (n) last = e[n - 1].t_us;
    return Status::Ok();
  }
  uint64_t count = 0;
  int64_t last = 0;
};

const std::vector<Event>& Events() {
  // Rows of neighbouring pixels firing together, as edges do: EVT3 vectors get used.
  static const std::vector<Event> ev = [] {
    auto e = test::RandomEvents(kEvents, 1280, 720, 0, kEvents / 20, 42);
    for (size_t i = 0; i + 4 < e.size(); i += 8)
      for (int k = 1; k < 4 && e[i].x + k < 1280; ++k) {
        e[i + k] = e[i];
        e[i + k].x = static_cast<uint16_t>(e[i].x + k);
      }
    return e;
  }();
  return ev;
}

using bench::TempDir;

void DecodeWords(benchmark::State& state, RawEncoding enc, const std::vector<uint8_t>& words) {
  CountingSink sink;
  for (auto _ : state) {
    auto dec = MakeRawDecoder(enc, 1280, 720);
    EventBatch batch(&sink);
    const Status st = dec->decode(words.data(), words.size(), 0, batch);
    if (!st.ok() || !batch.flush().ok()) state.SkipWithError(st.message().c_str());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kEvents);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * words.size());
  state.counters["bytes_per_event"] = static_cast<double>(words.size()) / kEvents;
}

void BM_DecodeEvt2(benchmark::State& state) {
  static const auto words = test::EncodeEvt2(Events());
  DecodeWords(state, RawEncoding::kEvt2, words);
}
BENCHMARK(BM_DecodeEvt2)->Unit(benchmark::kMillisecond);

void BM_DecodeEvt3(benchmark::State& state) {
  static const auto words = test::EncodeEvt3(Events());
  DecodeWords(state, RawEncoding::kEvt3, words);
}
BENCHMARK(BM_DecodeEvt3)->Unit(benchmark::kMillisecond);

void BM_DecodeEvt21(benchmark::State& state) {
  static const auto words = test::EncodeEvt21(Events(), false);
  DecodeWords(state, RawEncoding::kEvt21, words);
}
BENCHMARK(BM_DecodeEvt21)->Unit(benchmark::kMillisecond);

// The physical reference: copying the EVT2 payload once (4 bytes per event).
void BM_MemcpyEvt2Bytes(benchmark::State& state) {
  static const auto words = test::EncodeEvt2(Events());
  std::vector<uint8_t> dst(words.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), words.data(), words.size());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * words.size());
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kEvents);
}
BENCHMARK(BM_MemcpyEvt2Bytes)->Unit(benchmark::kMillisecond);

// And copying the decoded events (16 bytes per event), what every decoder must write.
void BM_MemcpyDecodedEvents(benchmark::State& state) {
  const auto& ev = Events();
  std::vector<Event> dst(ev.size());
  for (auto _ : state) {
    std::memcpy(dst.data(), ev.data(), ev.size() * sizeof(Event));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * ev.size() * sizeof(Event));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * kEvents);
}
BENCHMARK(BM_MemcpyDecodedEvents)->Unit(benchmark::kMillisecond);

// Readers on files (the page cache holds them after the first iteration).
void DecodeFile(benchmark::State& state, const std::string& path, uint64_t events) {
  const uint64_t bytes = fs::file_size(path);
  CountingSink sink;
  for (auto _ : state) {
    auto r = CreateReader(path, ReadOptions());
    if (!r.ok()) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
    const Status st = (*r)->decode(sink, Progress());
    if (!st.ok()) state.SkipWithError(st.message().c_str());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * events));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
}

void BM_ReadDat(benchmark::State& state) {
  static const std::string path = [] {
    std::string s = "% Version 2\n% Width 1280\n% Height 720\n";
    s += static_cast<char>(12);
    s += static_cast<char>(8);
    for (const Event& e : Events()) {
      const uint32_t t = static_cast<uint32_t>(e.t_us);
      const uint32_t d = e.x | (static_cast<uint32_t>(e.y) << 14) | (static_cast<uint32_t>(e.polarity) << 28);
      s.append(reinterpret_cast<const char*>(&t), 4);
      s.append(reinterpret_cast<const char*>(&d), 4);
    }
    const std::string p = TempDir() + "/bench.dat";
    test::WriteFile(p, s);
    return p;
  }();
  DecodeFile(state, path, kEvents);
}
BENCHMARK(BM_ReadDat)->Unit(benchmark::kMillisecond);

void BM_ReadCsv(benchmark::State& state) {
  static const std::string path = [] {
    EventBuffer b = std::move(EventBuffer::FromVector(Events())).value();
    WriteInput in;
    in.events = b.span();
    in.width = 1280;
    in.height = 720;
    const std::string p = TempDir() + "/bench.csv";
    if (!WriteCsv(p, in).ok()) return std::string();
    return p;
  }();
  DecodeFile(state, path, kEvents);
}
BENCHMARK(BM_ReadCsv)->Unit(benchmark::kMillisecond);

// The benchmark's events in packets of `n` (DV and cAER packets hold a few thousand).
std::vector<std::vector<Event>> InPackets(size_t n) {
  const auto& ev = Events();
  std::vector<std::vector<Event>> out;
  for (size_t i = 0; i < ev.size(); i += n) out.emplace_back(ev.begin() + i, ev.begin() + std::min(ev.size(), i + n));
  return out;
}

void BM_ReadAedat4Lz4(benchmark::State& state) {
  static const std::string path = [] {
    test::Aedat4Content c;
    c.width = 1280;
    c.height = 720;
    c.compression = 1;
    c.event_packets = InPackets(20000);
    const std::string p = TempDir() + "/bench.aedat4";
    test::WriteFile(p, test::BuildAedat4(c));
    return p;
  }();
  DecodeFile(state, path, kEvents);
}
BENCHMARK(BM_ReadAedat4Lz4)->Unit(benchmark::kMillisecond);

// jAER AEDAT 2.0, DAVIS346 layout (big-endian 8-byte records), the events folded onto 346x260.
void BM_ReadAedat2Davis(benchmark::State& state) {
  static const std::string path = [] {
    test::Aedat2DavisContent c;
    c.chip = "eu.seebetter.ini.chips.davis.DAVIS346B";
    c.height = 260;
    for (const Event& e : Events()) c.events.emplace_back(e.t_us, e.x % 346, e.y % 260, e.polarity);
    const std::string p = TempDir() + "/bench.aedat";
    test::WriteFile(p, test::BuildAedat2Davis(c));
    return p;
  }();
  DecodeFile(state, path, kEvents);
}
BENCHMARK(BM_ReadAedat2Davis)->Unit(benchmark::kMillisecond);

// cAER AEDAT 3.1, polarity packets of 20 k events.
void BM_ReadAedat31(benchmark::State& state) {
  static const std::string path = [] {
    test::Aedat3Content c;
    c.source = "bench";
    c.polarity_packets = InPackets(20000);
    const std::string p = TempDir() + "/bench3.aedat";
    test::WriteFile(p, test::BuildAedat31(c));
    return p;
  }();
  DecodeFile(state, path, kEvents);
}
BENCHMARK(BM_ReadAedat31)->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------- 100 M events

using bench::BigRaw;
using bench::kBigEvents;

void BM_FirstOpen100M(benchmark::State& state) {
  const std::string src = BigRaw();
  for (auto _ : state) {
    const std::string cache = TempDir() + "/cache-first";
    fs::remove_all(cache);
    OpenOptions o;
    o.cache_dir = cache;
    auto r = OpenRecording(src, o);
    if (!r.ok() || (*r)->events.size() != kBigEvents) state.SkipWithError("open failed");
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kBigEvents));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * fs::file_size(src)));
}
BENCHMARK(BM_FirstOpen100M)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_ReOpenCached100M(benchmark::State& state) {
  const std::string src = BigRaw();
  const std::string cache = TempDir() + "/cache-reopen";
  OpenOptions o;
  o.cache_dir = cache;
  {
    auto warm = OpenRecording(src, o);  // builds the cache once
    if (!warm.ok()) {
      state.SkipWithError(warm.status().message().c_str());
      return;
    }
  }
  size_t sliced = 0;
  std::mt19937 rng(3);
  for (auto _ : state) {
    auto r = OpenRecording(src, o);
    if (!r.ok() || !(*r)->from_cache) {
      state.SkipWithError("re-open did not map the cache");
      return;
    }
    sliced += (*r)->events.slice(rng() % 5'000'000, 5'000'000).size() > 0;
  }
  state.counters["from_cache"] = static_cast<double>(sliced) / state.iterations();
}
BENCHMARK(BM_ReOpenCached100M)->Unit(benchmark::kMillisecond);

// The contents check of the 1.6 GB cache (its body checksum, as the background
// check of every re-open computes it), beside a memcpy of the decoded events.
void BM_CacheContentsCheck100M(benchmark::State& state) {
  const std::string src = BigRaw();
  OpenOptions o;
  o.cache_dir = TempDir() + "/cache-reopen";
  std::string cache;
  {
    auto r = OpenRecording(src, o);
    if (!r.ok() || (*r)->cache_path.empty()) {
      state.SkipWithError("no cache");
      return;
    }
    cache = (*r)->cache_path;
  }
  for (auto _ : state) {
    auto r = MapCache(cache, nullptr, BodyCheck::kNow);
    if (!r.ok()) state.SkipWithError(r.status().message().c_str());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * fs::file_size(cache)));
}
BENCHMARK(BM_CacheContentsCheck100M)->Unit(benchmark::kMillisecond);

// A 33 ms window anywhere in the mapped 100 M event recording.
void BM_SliceMapped100M(benchmark::State& state) {
  const std::string src = BigRaw();
  OpenOptions o;
  o.cache_dir = TempDir() + "/cache-reopen";
  auto r = OpenRecording(src, o);
  if (!r.ok()) {
    state.SkipWithError(r.status().message().c_str());
    return;
  }
  std::mt19937 rng(5);
  for (auto _ : state) {
    const int64_t t0 = rng() % (5'000'000 - 33'333);
    benchmark::DoNotOptimize((*r)->events.slice(t0, t0 + 33'333).data());
  }
}
BENCHMARK(BM_SliceMapped100M);

}  // namespace
}  // namespace saccade::io
