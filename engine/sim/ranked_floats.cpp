#include "engine/sim/ranked_floats.h"

#include <algorithm>
#include <cassert>
#include <cstring>

namespace saccade::sim {

namespace {

uint32_t BitsOf(float v) {
  uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

float FloatOf(uint32_t b) {
  float v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

}  // namespace

RankedFloats::RankedFloats(size_t n)
    : bits_(n, 0), bucket_count_(kBuckets, 0), group_count_(kGroups, 0) {
  bucket_count_[0] = group_count_[0] = static_cast<uint32_t>(n);
}

float RankedFloats::operator[](size_t i) const { return FloatOf(bits_[i]); }

void RankedFloats::count(uint32_t bits, int delta) {
  const uint32_t b = BucketOf(bits);
  bucket_count_[b] += static_cast<uint32_t>(delta);
  group_count_[b >> kGroupBits] += static_cast<uint32_t>(delta);
}

void RankedFloats::set(size_t i, float v) {
  uint32_t bits = BitsOf(v);
  // -0 is +0; a number below zero, outside the contract, is taken as +0 too rather than
  // counted past the buckets.
  if (bits >> 31) bits = 0;
  if (bits == bits_[i]) return;
  count(bits_[i], -1);
  count(bits, +1);
  bits_[i] = bits;
}

void RankedFloats::locate(size_t k, uint32_t* bucket, size_t* rank) const {
  size_t g = 0;
  for (; k >= group_count_[g]; ++g) k -= group_count_[g];
  uint32_t b = static_cast<uint32_t>(g << kGroupBits);
  for (; k >= bucket_count_[b]; ++b) k -= bucket_count_[b];
  *bucket = b, *rank = k;
}

uint32_t RankedFloats::top_bucket() const {
  size_t g = kGroups - 1;
  while (group_count_[g] == 0) --g;
  uint32_t b = static_cast<uint32_t>(((g + 1) << kGroupBits) - 1);
  while (bucket_count_[b] == 0) --b;
  return b;
}

RankedFloats::KthAndMax RankedFloats::kth_and_max(size_t k) const {
  assert(k < bits_.size());
  uint32_t kb;
  size_t rank;
  locate(k, &kb, &rank);
  const uint32_t tb = top_bucket();
  // The values of both buckets, read from all: a few hundred kilobytes at memory speed, in
  // blocks tested by a loop the compiler vectorises (most blocks hold neither bucket).
  members_.clear();
  const uint32_t* bits = bits_.data();
  const size_t n = bits_.size();
  constexpr size_t kBlock = 32;
  for (size_t i0 = 0; i0 < n; i0 += kBlock) {
    const size_t m = std::min(kBlock, n - i0);
    uint32_t hit = 0;
    for (size_t j = 0; j < m; ++j) {
      const uint32_t b = BucketOf(bits[i0 + j]);
      hit |= static_cast<uint32_t>(b == kb) | static_cast<uint32_t>(b == tb);
    }
    if (!hit) continue;
    for (size_t j = 0; j < m; ++j) {
      const uint32_t b = BucketOf(bits[i0 + j]);
      if (b == kb || b == tb) members_.push_back(bits[i0 + j]);
    }
  }
  // The largest is the top bucket's largest, and no bucket's value is larger; the k-th is
  // the rank-th of its own bucket's values.
  const uint32_t largest = *std::max_element(members_.begin(), members_.end());
  const auto own_end = std::partition(members_.begin(), members_.end(),
                                      [kb](uint32_t v) { return BucketOf(v) == kb; });
  const auto kth = members_.begin() + static_cast<std::ptrdiff_t>(rank);
  assert(kth < own_end);
  std::nth_element(members_.begin(), kth, own_end);
  return KthAndMax{FloatOf(*kth), FloatOf(largest)};
}

}  // namespace saccade::sim
