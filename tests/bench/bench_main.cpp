// saccade-bench: every benchmark of the project in one binary (Google Benchmark).
// Run a Release build: build/tests/saccade-bench --benchmark_filter=Slice
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
