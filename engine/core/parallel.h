// ParallelFor over a range with a persistent pool of worker threads (one per
// core). Work is split into contiguous blocks so each thread touches its own
// rows of an image; the call returns when every block is done.
#pragma once

#include <cstddef>
#include <functional>

namespace saccade {

// Calls fn(begin, end) on disjoint blocks covering [0, n). Blocks are formed
// deterministically from n and the thread count, so results that depend only on
// the block boundaries are reproducible.
void ParallelFor(size_t n, const std::function<void(size_t begin, size_t end)>& fn);

// Calls fn(begin, end) on chunks of `chunk` items covering [0, n), which the
// threads take in turn until none is left: for work whose cost varies along the
// range (image rows of different content). Which thread runs a chunk is not
// fixed, so fn must write only what depends on its own items.
void ParallelForChunks(size_t n, size_t chunk, const std::function<void(size_t begin, size_t end)>& fn);

// Number of threads ParallelFor uses (at least 1).
size_t ParallelThreads();

}  // namespace saccade
