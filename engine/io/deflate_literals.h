// Deflate (RFC 1951) blocks of literals only, each block with Huffman codes fitted
// to its own bytes ("Huffman only"). For data with no repeats worth looking for, as
// images with sensor noise after PNG's row filter, this is as small as LZ77 coding
// (within the bytes' order-0 entropy) at a fraction of a matcher's time; for data
// with long repeats (flat images) it is far larger, and a matcher is the choice.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace saccade::io {

// Code lengths of at most max_bits bits (deflate: 15, 7 for the lengths) for symbols 0..n-1 seen
// count[s] times: 0 for symbols not seen, a complete prefix code over the others
// (with two or more of them; one seen symbol gets length 1 and a second symbol,
// the lowest other, length 1 as well, so that the code is complete). Optimal
// (Huffman) when that fits max_bits; otherwise the counts are halved until it does.
void HuffmanLengths(const uint32_t* count, int n, int max_bits, uint8_t* length);

// A raw deflate stream built block by block. Blocks are not byte-aligned: bits
// left over from one go before the next, and the last block pads its last byte.
class LiteralDeflater {
 public:
  // Appends to `out` one block coding data[0, n), the stream's last when `last`.
  void add_block(const uint8_t* data, size_t n, bool last, std::vector<uint8_t>* out);

 private:
  uint64_t bits_ = 0;  // bits not yet whole bytes, first bit lowest
  int nbits_ = 0;
  bool finished_ = false;
};

}  // namespace saccade::io
