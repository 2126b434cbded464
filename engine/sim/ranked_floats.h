// A set of non-negative floats that changes a few values at a time, with its k-th
// smallest and its largest at any time: what std::nth_element and std::max_element
// of a copy give, without copying and reordering all of them after every change.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace saccade::sim {

class RankedFloats {
 public:
  // n values, all +0.
  explicit RankedFloats(size_t n);

  size_t size() const { return bits_.size(); }
  float operator[](size_t i) const;
  // values[i] = v, v >= 0 (a NaN counts as larger than every number; -0, and a value
  // below zero, which is a caller's error, as +0).
  void set(size_t i, float v);

  // The k-th smallest value (k < size(), 0 the smallest) and the largest.
  struct KthAndMax {
    float kth, max;
  };
  KthAndMax kth_and_max(size_t k) const;

 private:
  // Values are kept as their bits, which order non-negative floats as the floats do, and
  // counted in buckets of their top 16 bits (2^-7 of an octave wide), the buckets in groups.
  static constexpr int kBucketBits = 16, kGroupBits = 8;
  static constexpr size_t kBuckets = size_t{1} << (kBucketBits - 1);  // the sign bit is 0
  static constexpr size_t kGroups = kBuckets >> kGroupBits;
  static uint32_t BucketOf(uint32_t bits) { return bits >> (32 - kBucketBits); }
  void count(uint32_t bits, int delta);
  // The bucket holding the value of rank k, and k's rank within it.
  void locate(size_t k, uint32_t* bucket, size_t* rank) const;
  uint32_t top_bucket() const;

  std::vector<uint32_t> bits_;
  std::vector<uint32_t> bucket_count_, group_count_;
  mutable std::vector<uint32_t> members_;  // a query's values of one bucket
};

}  // namespace saccade::sim
