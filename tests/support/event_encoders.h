// Encoders of synthetic event streams into Prophesee word formats, for decoder
// tests and benchmarks. They produce exactly what the decoders must read back.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/event.h"
#include "engine/io/recording.h"

namespace saccade::test {

// EVT 2.0 words (no header): TIME_HIGH whenever t >> 6 changes, then CD / trigger words.
std::vector<uint8_t> EncodeEvt2(const std::vector<Event>& events, const std::vector<io::Trigger>& triggers = {});
// EVT 2.1 words; events with the same t, y, polarity and x within one 32-pixel group share a word.
std::vector<uint8_t> EncodeEvt21(const std::vector<Event>& events, bool legacy_order);
// EVT 3.0 words, consistent with the decoder's time rule (a falling time-low carries).
// Runs of events with equal t, y, polarity and consecutive x become VECT_12 words.
std::vector<uint8_t> EncodeEvt3(const std::vector<Event>& events, const std::vector<io::Trigger>& triggers = {});

// The same encoding in parts (for streams too large to hold): each append()
// continues the words of the previous one.
class Evt3Encoder {
 public:
  void append(const std::vector<Event>& events, const std::vector<io::Trigger>& triggers, std::vector<uint8_t>* out);

 private:
  static void put(uint32_t type, uint32_t payload, std::vector<uint8_t>* out);
  void set_time(int64_t t, std::vector<uint8_t>* out);
  bool started_ = false;
  int64_t base_ = 0;  // the decoder's time_base_ / 4096
  uint32_t word_ = 0, low_ = 0;
  int y_ = -1;
};

// A RAW file: header lines (each "% key value") and the payload.
std::string RawFile(const std::vector<std::string>& header_lines, const std::vector<uint8_t>& payload,
                    bool end_line = true);

void WriteFile(const std::string& path, const std::string& bytes);
// Writes `bytes` to NAME in the test's scratch folder and returns the path.
std::string WriteScratchFile(const std::string& name, const std::string& bytes);
std::string ReadFile(const std::string& path);

}  // namespace saccade::test
