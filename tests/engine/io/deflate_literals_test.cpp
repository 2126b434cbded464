#include "engine/io/deflate_literals.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace saccade::io {
namespace {

// Kraft's sum over the lengths given, in units of 2^-15: 32768 for a complete prefix code.
uint64_t Kraft(const std::vector<uint8_t>& length) {
  uint64_t sum = 0;
  for (uint8_t l : length)
    if (l) sum += uint64_t{1} << (15 - l);
  return sum;
}

std::vector<uint8_t> Lengths(const std::vector<uint32_t>& count, int max_bits) {
  std::vector<uint8_t> length(count.size());
  HuffmanLengths(count.data(), static_cast<int>(count.size()), max_bits, length.data());
  return length;
}

// The raw deflate stream decoded by zlib.
std::vector<uint8_t> Inflate(const std::vector<uint8_t>& z, size_t expected) {
  std::vector<uint8_t> out(expected + 16);
  z_stream s{};
  EXPECT_EQ(inflateInit2(&s, -15), Z_OK);
  s.next_in = const_cast<uint8_t*>(z.data());
  s.avail_in = static_cast<uInt>(z.size());
  s.next_out = out.data();
  s.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(inflate(&s, Z_FINISH), Z_STREAM_END) << (s.msg ? s.msg : "");
  EXPECT_EQ(s.avail_in, 0u) << "bytes after the last block";
  out.resize(s.total_out);
  inflateEnd(&s);
  return out;
}

// Bytes of the block's empirical order-0 entropy: what no code of single bytes beats.
double EntropyBytes(const std::vector<uint8_t>& d) {
  std::vector<double> h(256, 0);
  for (uint8_t b : d) ++h[b];
  double bits = 0;
  for (double c : h)
    if (c) bits -= c * std::log2(c / static_cast<double>(d.size()));
  return bits / 8;
}

TEST(HuffmanLengths, KnownCodesAndUnseenSymbols) {
  EXPECT_EQ(Lengths({1, 1, 2, 4}, 15), (std::vector<uint8_t>{3, 3, 2, 1}));
  EXPECT_EQ(Lengths({5, 0, 5, 0, 5, 5}, 15), (std::vector<uint8_t>{2, 0, 2, 0, 2, 2}));
  // One symbol seen: it and the lowest other get one bit each, a complete code.
  EXPECT_EQ(Lengths({0, 0, 9}, 15), (std::vector<uint8_t>{1, 0, 1}));
  EXPECT_EQ(Lengths({9, 0, 0}, 15), (std::vector<uint8_t>{1, 1, 0}));
  EXPECT_EQ(Lengths({0, 0, 0}, 15), (std::vector<uint8_t>{0, 0, 0}));
}

TEST(HuffmanLengths, DeepTreesAreCutToTheLimitAndStayComplete) {
  // Fibonacci counts make Huffman's tree a chain: 29 bits deep for 30 symbols.
  std::vector<uint32_t> fib = {1, 1};
  while (fib.size() < 30) fib.push_back(fib[fib.size() - 1] + fib[fib.size() - 2]);
  const std::vector<uint8_t> free = Lengths(fib, 29);
  EXPECT_EQ(*std::max_element(free.begin(), free.end()), 29);
  for (int max_bits : {15, 7, 5}) {
    const std::vector<uint8_t> cut = Lengths(fib, max_bits);
    EXPECT_LE(*std::max_element(cut.begin(), cut.end()), max_bits);
    EXPECT_EQ(Kraft(cut), 32768u) << "max " << max_bits;
    // The most frequent symbol keeps the shortest code.
    EXPECT_EQ(*std::min_element(cut.begin(), cut.end()), cut.back());
  }
  std::mt19937 rng(5);
  for (int rep = 0; rep < 50; ++rep) {
    std::vector<uint32_t> c(257);
    for (auto& x : c) x = rng() % 3 == 0 ? 0 : 1 + (rng() % (1u << (rng() % 20)));
    const std::vector<uint8_t> l = Lengths(c, 15);
    EXPECT_EQ(Kraft(l), 32768u);
    for (size_t s = 0; s < c.size(); ++s) EXPECT_EQ(l[s] == 0, c[s] == 0);
  }
}

TEST(LiteralDeflater, ZlibDecodesEveryKindOfBlock) {
  std::mt19937 rng(11);
  std::vector<std::vector<uint8_t>> blocks;
  blocks.push_back({});                               // empty
  blocks.push_back({42});                             // one byte
  blocks.push_back({7, 7, 7});                        // one value
  blocks.push_back(std::vector<uint8_t>(100000, 0));  // one value, long
  std::vector<uint8_t> all(256 * 50);
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<uint8_t>(i);
  blocks.push_back(all);  // every value equally
  // Byte s seen Fibonacci(s) times: Huffman's code would be 24 bits deep, past deflate's 15.
  std::vector<uint8_t> skewed;
  for (uint32_t s = 0, a = 1, b = 1; s < 25; ++s, b = a + b, a = b - a)
    skewed.insert(skewed.end(), a, static_cast<uint8_t>(s));
  std::shuffle(skewed.begin(), skewed.end(), rng);
  std::vector<uint32_t> counts(256, 0);
  for (uint8_t b : skewed) ++counts[b];
  const std::vector<uint8_t> free = Lengths(counts, 15 + 15);
  EXPECT_GT(*std::max_element(free.begin(), free.end()), 15);
  blocks.push_back(skewed);
  std::vector<uint8_t> noise(262145);
  std::normal_distribution<double> normal(0, 6);
  for (auto& b : noise) b = static_cast<uint8_t>(static_cast<int>(std::lround(normal(rng))) & 255);
  blocks.push_back(noise);
  // Each block alone as a stream, then all of them in one stream.
  std::vector<uint8_t> joined;
  LiteralDeflater all_in_one;
  std::vector<uint8_t> z_all;
  for (size_t k = 0; k < blocks.size(); ++k) {
    LiteralDeflater d;
    std::vector<uint8_t> z;
    d.add_block(blocks[k].data(), blocks[k].size(), true, &z);
    EXPECT_EQ(Inflate(z, blocks[k].size()), blocks[k]) << "block " << k;
    all_in_one.add_block(blocks[k].data(), blocks[k].size(), k + 1 == blocks.size(), &z_all);
    joined.insert(joined.end(), blocks[k].begin(), blocks[k].end());
  }
  EXPECT_EQ(Inflate(z_all, joined.size()), joined);
}

TEST(LiteralDeflater, NoisyBytesCodeWithinAPerCentOfTheirEntropy) {
  // Filtered rows of a noisy frame are near i.i.d. small differences.
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0, 4);
  std::vector<uint8_t> d(262144);
  for (auto& b : d) b = static_cast<uint8_t>(static_cast<int>(std::lround(normal(rng))) & 255);
  LiteralDeflater deflater;
  std::vector<uint8_t> z;
  deflater.add_block(d.data(), d.size(), true, &z);
  const double bound = EntropyBytes(d);
  EXPECT_GE(static_cast<double>(z.size()), bound);
  EXPECT_LE(static_cast<double>(z.size()), 1.01 * bound + 200) << "entropy " << bound << " bytes";
  EXPECT_EQ(Inflate(z, d.size()), d);
}

}  // namespace
}  // namespace saccade::io
