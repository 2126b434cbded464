#include "engine/io/deflate_literals.h"

#include <algorithm>
#include <array>

// The block format is RFC 1951's: a dynamic-Huffman block (BTYPE 10) whose
// literal/length code covers the 256 byte values and the end of block, one
// distance code of one bit (section 3.2.7: "one distance code ... is encoded using
// one bit"; it is never used), the code lengths run-length coded with symbols
// 16-18 and sent under their own code, in the order of section 3.2.7.

namespace saccade::io {

namespace {

constexpr int kLiterals = 257;                 // bytes 0-255 and the end of block, 256
constexpr size_t kMaxBlock = size_t{1} << 24;  // bytes per block: counts far from overflowing

uint32_t Reverse(uint32_t code, int bits) {
  uint32_t r = 0;
  for (int k = 0; k < bits; ++k, code >>= 1) r = (r << 1) | (code & 1);
  return r;
}

// RFC 1951 section 3.2.2's canonical codes for the lengths, bit-reversed: deflate
// sends a Huffman code's first bit first, in a stream packed from each byte's lowest bit.
void CanonicalCodes(const uint8_t* length, int n, uint32_t* code) {
  int per_length[16] = {0};
  for (int s = 0; s < n; ++s) ++per_length[length[s]];
  per_length[0] = 0;
  uint32_t next[16] = {0}, c = 0;
  for (int b = 1; b < 16; ++b) next[b] = c = (c + static_cast<uint32_t>(per_length[b - 1])) << 1;
  for (int s = 0; s < n; ++s) code[s] = length[s] ? Reverse(next[length[s]]++, length[s]) : 0;
}

// Bits to bytes, first bit lowest; fewer than 8 bits are held between calls.
struct BitSink {
  uint64_t acc;
  int n;
  uint8_t* out;
  void put(uint32_t value, int bits) {
    acc |= static_cast<uint64_t>(value) << n;
    n += bits;
    while (n >= 8) *out++ = static_cast<uint8_t>(acc), acc >>= 8, n -= 8;
  }
};

// The code lengths run-length coded: symbol 0-15 a length, 16 the previous one 3-6
// times, 17 zero 3-10 times, 18 zero 11-138 times, with the count in extra bits.
struct LengthSymbol {
  uint8_t symbol, extra_bits, extra;
};

std::vector<LengthSymbol> RunLengths(const uint8_t* length, int n) {
  std::vector<LengthSymbol> out;
  for (int k = 0; k < n;) {
    const uint8_t v = length[k];
    int run = 1;
    while (k + run < n && length[k + run] == v) ++run;
    k += run;
    if (v == 0) {
      for (; run >= 11; run -= std::min(run, 138))
        out.push_back({18, 7, static_cast<uint8_t>(std::min(run, 138) - 11)});
      if (run >= 3) out.push_back({17, 3, static_cast<uint8_t>(run - 3)}), run = 0;
      for (; run > 0; --run) out.push_back({0, 0, 0});
    } else {
      out.push_back({v, 0, 0});
      for (--run; run >= 3; run -= std::min(run, 6))
        out.push_back({16, 2, static_cast<uint8_t>(std::min(run, 6) - 3)});
      for (; run > 0; --run) out.push_back({v, 0, 0});
    }
  }
  return out;
}

}  // namespace

void HuffmanLengths(const uint32_t* count, int n, int max_bits, uint8_t* length) {
  std::fill(length, length + n, uint8_t{0});
  std::vector<int> used;
  for (int s = 0; s < n; ++s)
    if (count[s]) used.push_back(s);
  if (used.empty()) return;
  if (used.size() == 1) {
    length[used[0]] = 1;
    if (n > 1) length[used[0] == 0 ? 1 : 0] = 1;
    return;
  }
  std::vector<uint64_t> c(count, count + n);
  const size_t m = used.size();
  std::vector<uint64_t> weight(2 * m - 1);
  std::vector<size_t> parent(2 * m - 1), depth(2 * m - 1);
  while (true) {
    // Huffman's construction with two queues: the leaves by count (then symbol, so
    // that ties do not depend on the sort), and the merged nodes, made in order of weight.
    std::vector<int> order = used;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return c[a] != c[b] ? c[a] < c[b] : a < b; });
    for (size_t i = 0; i < m; ++i) weight[i] = c[order[i]];
    size_t leaf = 0, merged = m;
    const auto lightest = [&](size_t made) {
      if (leaf < m && (merged >= made || weight[leaf] <= weight[merged])) return leaf++;
      return merged++;
    };
    for (size_t made = m; made < 2 * m - 1; ++made) {
      const size_t a = lightest(made), b = lightest(made);
      weight[made] = weight[a] + weight[b];
      parent[a] = parent[b] = made;
    }
    depth[2 * m - 2] = 0;
    size_t deepest = 0;
    for (size_t k = 2 * m - 2; k-- > 0;) depth[k] = depth[parent[k]] + 1;
    for (size_t i = 0; i < m; ++i) deepest = std::max(deepest, depth[i]);
    if (deepest <= static_cast<size_t>(max_bits)) {
      for (size_t i = 0; i < m; ++i) length[order[i]] = static_cast<uint8_t>(depth[i]);
      return;
    }
    // Too deep: flatter counts give a shallower tree (all equal: ceil(log2 m) bits).
    for (int s : used) c[s] = std::max<uint64_t>(1, c[s] / 2);
  }
}

void LiteralDeflater::add_block(const uint8_t* data, size_t n, bool last,
                                std::vector<uint8_t>* out) {
  if (finished_) return;
  for (; n > kMaxBlock; data += kMaxBlock, n -= kMaxBlock) add_block(data, kMaxBlock, false, out);

  // Byte counts, four tables so that runs of one byte do not wait on one counter.
  std::array<std::array<uint32_t, 256>, 4> h{};
  size_t i = 0;
  for (; i + 4 <= n; i += 4)
    ++h[0][data[i]], ++h[1][data[i + 1]], ++h[2][data[i + 2]], ++h[3][data[i + 3]];
  for (; i < n; ++i) ++h[0][data[i]];
  uint32_t count[kLiterals];
  for (int s = 0; s < 256; ++s) count[s] = h[0][s] + h[1][s] + h[2][s] + h[3][s];
  count[256] = 1;
  uint8_t length[kLiterals + 1];
  HuffmanLengths(count, kLiterals, 15, length);
  length[kLiterals] = 1;  // the distance code
  uint32_t code[kLiterals];
  CanonicalCodes(length, kLiterals, code);

  const std::vector<LengthSymbol> rle = RunLengths(length, kLiterals + 1);
  uint32_t rle_count[19] = {0};
  for (const LengthSymbol& e : rle) ++rle_count[e.symbol];
  uint8_t rle_length[19];
  HuffmanLengths(rle_count, 19, 7, rle_length);
  uint32_t rle_code[19];
  CanonicalCodes(rle_length, 19, rle_code);
  static constexpr uint8_t kOrder[19] = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                         11, 4,  12, 3, 13, 2, 14, 1, 15};
  int hclen = 19;
  while (hclen > 4 && rle_length[kOrder[hclen - 1]] == 0) --hclen;

  // At most 15 bits a byte, and the header's few hundred.
  const size_t start = out->size();
  out->resize(start + 2 * n + 1024);
  BitSink sink{bits_, nbits_, out->data() + start};
  sink.put(last ? 1 : 0, 1);
  sink.put(2, 2);  // dynamic Huffman codes
  sink.put(kLiterals - 257, 5);
  sink.put(0, 5);  // one distance code
  sink.put(static_cast<uint32_t>(hclen - 4), 4);
  for (int k = 0; k < hclen; ++k) sink.put(rle_length[kOrder[k]], 3);
  for (const LengthSymbol& e : rle) {
    sink.put(rle_code[e.symbol], rle_length[e.symbol]);
    if (e.extra_bits) sink.put(e.extra, e.extra_bits);
  }

  // The bytes, two codes (30 bits at most) between flushes of 32 bits.
  uint32_t entry[256];
  for (int s = 0; s < 256; ++s) entry[s] = code[s] | static_cast<uint32_t>(length[s]) << 24;
  uint64_t acc = sink.acc;
  int bits = sink.n;
  uint8_t* o = sink.out;
  const auto flush32 = [&]() {
    if (bits < 32) return;
    o[0] = static_cast<uint8_t>(acc), o[1] = static_cast<uint8_t>(acc >> 8);
    o[2] = static_cast<uint8_t>(acc >> 16), o[3] = static_cast<uint8_t>(acc >> 24);
    o += 4, acc >>= 32, bits -= 32;
  };
  for (i = 0; i + 2 <= n; i += 2) {
    const uint32_t a = entry[data[i]], b = entry[data[i + 1]];
    acc |= static_cast<uint64_t>(a & 0xffffff) << bits;
    bits += static_cast<int>(a >> 24);
    acc |= static_cast<uint64_t>(b & 0xffffff) << bits;
    bits += static_cast<int>(b >> 24);
    flush32();
  }
  if (i < n) {
    acc |= static_cast<uint64_t>(entry[data[i]] & 0xffffff) << bits;
    bits += static_cast<int>(entry[data[i]] >> 24);
    flush32();
  }
  // The end of block after the bits still held (fewer than 32), which put drains.
  BitSink tail{acc, bits, o};
  tail.put(code[256], length[256]);
  if (last) {
    if (tail.n > 0) *tail.out++ = static_cast<uint8_t>(tail.acc);
    tail.acc = 0, tail.n = 0;
    finished_ = true;
  }
  bits_ = tail.acc, nbits_ = tail.n;
  out->resize(static_cast<size_t>(tail.out - out->data()));
}

}  // namespace saccade::io
