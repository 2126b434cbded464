// A growable array of events in anonymous memory that grows without copying:
// capacity doubles by mremap, which moves page-table entries, not bytes. So a
// recording decoded into memory peaks at its own size (a std::vector peaks at
// three times the old size while it reallocates and copies), and appending
// stays at memory speed however long the recording. Large stores ask for
// transparent huge pages (fewer page faults while filling).
#pragma once

#include <cstddef>
#include <cstring>
#include <utility>

#include "engine/core/event.h"

namespace saccade {

class EventStore {
 public:
  EventStore() = default;
  ~EventStore();
  EventStore(EventStore&& o) noexcept { swap(o); }
  EventStore& operator=(EventStore&& o) noexcept {
    EventStore tmp(std::move(o));
    swap(tmp);
    return *this;
  }
  EventStore(const EventStore&) = delete;
  EventStore& operator=(const EventStore&) = delete;

  size_t size() const { return size_; }
  size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }
  const Event* data() const { return data_; }
  Event* data() { return data_; }
  const Event& back() const { return data_[size_ - 1]; }
  const Event& operator[](size_t i) const { return data_[i]; }

  // Throws std::bad_alloc when the system has no memory to give.
  void reserve(size_t n);
  void push_back(const Event& e) {
    if (size_ == capacity_) grow(size_ + 1);
    data_[size_++] = e;
  }
  void append(const Event* e, size_t n) {
    if (n == 0) return;
    if (size_ + n > capacity_) grow(size_ + n);
    std::memcpy(data_ + size_, e, n * sizeof(Event));
    size_ += n;
  }

 private:
  void grow(size_t at_least);
  void swap(EventStore& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
  }

  Event* data_ = nullptr;
  size_t size_ = 0;
  size_t capacity_ = 0;  // events; the mapping is capacity_ * sizeof(Event) bytes
};

}  // namespace saccade
