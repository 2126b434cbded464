#include "engine/core/event_store.h"

#include <sys/mman.h>

#include <algorithm>
#include <new>

namespace saccade {

namespace {

constexpr size_t kMinEvents = 4096;               // 64 KiB
constexpr size_t kHugeBytes = size_t{2} << 20;    // a transparent huge page

void AdviseHuge(void* p, size_t bytes) {
#ifdef MADV_HUGEPAGE
  if (bytes >= kHugeBytes) ::madvise(p, bytes, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace

EventStore::~EventStore() {
  if (data_) ::munmap(data_, capacity_ * sizeof(Event));
}

void EventStore::reserve(size_t n) {
  if (n > capacity_) grow(n);
}

void EventStore::grow(size_t at_least) {
  size_t cap = std::max({at_least, capacity_ * 2, kMinEvents});
  const size_t bytes = cap * sizeof(Event);
  void* p;
  if (!data_) {
    p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  } else {
    p = ::mremap(data_, capacity_ * sizeof(Event), bytes, MREMAP_MAYMOVE);
  }
  if (p == MAP_FAILED) throw std::bad_alloc();
  AdviseHuge(p, bytes);
  data_ = static_cast<Event*>(p);
  capacity_ = cap;
}

}  // namespace saccade
