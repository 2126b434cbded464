// libFuzzer target of the live stream decoders: the input is a stream (RAW,
// AEDAT 4.0 file or network framing, AEDAT 2.0, CSV), fed in pieces whose size
// the first byte picks, then finished. Any outcome but a crash, a leak or a
// hang is fine: damage must come back as a Status.
#include <algorithm>
#include <cstdint>
#include <string>

#include "engine/io/decode_sink.h"
#include "engine/live/stream_decoder.h"

using namespace saccade;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const size_t piece = 1 + (data[0] & 0x3F) * 37;
  const bool sized = (data[0] & 0x40) != 0;  // CSV and headerless streams need a sensor size
  ++data;
  --size;
  io::ReadOptions read;
  if (sized) {
    read.width = 640;
    read.height = 480;
  }
  const std::string head(reinterpret_cast<const char*>(data), std::min<size_t>(size, 64));
  auto dec = live::MakeStreamDecoder(head, read, "fuzz");
  if (!dec.ok()) return 0;
  io::MemorySink sink;
  for (size_t i = 0; i < size; i += piece)
    if (!(*dec)->feed(data + i, std::min(piece, size - i), sink).ok()) return 0;
  (void)(*dec)->finish();
  return 0;
}
