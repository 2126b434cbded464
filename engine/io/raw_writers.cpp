// Prophesee RAW writers: EVT 2.0 (32-bit words) and EVT 3.0 (16-bit words,
// vectorised), each behind the text header Prophesee's tools read.
#include <algorithm>
#include <map>
#include <vector>

#include "engine/io/raw_header.h"
#include "engine/io/writers.h"

namespace saccade::io {

namespace {

bool Report(const Progress& p, size_t i, size_t n, const char* stage) {
  return p.report(n ? static_cast<double>(i) / n : 1.0, stage);
}

// The RAW text header: the recording's identifying keys and its geometry.
std::string HeaderFor(const WriteInput& in, const char* evt, const char* format) {
  std::map<std::string, std::string> keys;
  for (const char* k : {"serial_number", "plugin_name", "system_ID", "date", "Date", "integrator_name"})
    if (auto it = in.metadata.find(k); it != in.metadata.end()) keys[k] = it->second;
  keys["evt"] = evt;
  keys["format"] = std::string(format) + ";height=" + std::to_string(in.height) + ";width=" + std::to_string(in.width);
  keys["geometry"] = std::to_string(in.width) + "x" + std::to_string(in.height);
  keys["generator"] = "saccade";
  return FormatRawHeader(keys);
}

// Checks what RAW cannot hold, opens the file and writes its header.
Status StartRaw(const WriteInput& in, const std::string& encoding, AtomicFile* f) {
  SACCADE_RETURN_IF_ERROR(RawCanHold(encoding, in.width, in.height, in.events.empty() ? nullptr : &in.events.front()));
  SACCADE_RETURN_IF_ERROR(f->open());
  return f->write(RawStreamHeader(in, encoding));
}

// `in` with its triggers in time order (a stable sort: triggers at one time keep
// theirs). RAW words carry time deltas, so a trigger out of order would move the
// time of every event after it.
const WriteInput& WithTriggersInOrder(const WriteInput& in, WriteInput* copy) {
  const auto earlier = [](const Trigger& a, const Trigger& b) { return a.t_us < b.t_us; };
  if (std::is_sorted(in.triggers.begin(), in.triggers.end(), earlier)) return in;
  *copy = in;
  std::stable_sort(copy->triggers.begin(), copy->triggers.end(), earlier);
  return *copy;
}

// Walks the events and the triggers in time order (a trigger before the events
// at its time; triggers before 0 are dropped): put_trigger(trigger) for each
// trigger, put_events(i) for the events from i on, returning the index after
// the ones it encoded. The words go to the file whenever the buffer nearly fills.
template <class WordT, class Out, class PutTrigger, class PutEvents>
Status EncodeInTimeOrder(const WriteInput& in, std::vector<WordT>* words, const char* stage, const Progress& progress,
                         Out* f, PutTrigger put_trigger, PutEvents put_events) {
  constexpr size_t kFlushWords = size_t{1} << 16;
  words->reserve(kFlushWords + 64);
  const EventSpan& ev = in.events;
  size_t ti = 0;
  for (size_t i = 0;;) {
    while (ti < in.triggers.size() && (i == ev.size() || in.triggers[ti].t_us <= ev[i].t_us)) {
      const Trigger& tr = in.triggers[ti++];
      if (tr.t_us >= 0) put_trigger(tr);
    }
    if (i == ev.size()) break;
    i = put_events(i);
    if (words->size() >= kFlushWords) {
      SACCADE_RETURN_IF_ERROR(f->write(words->data(), words->size() * sizeof(WordT)));
      words->clear();
      if (!Report(progress, i, ev.size(), stage)) return Status::Cancelled("writing cancelled");
    }
  }
  SACCADE_RETURN_IF_ERROR(f->write(words->data(), words->size() * sizeof(WordT)));
  return f->commit();
}

// Bytes in memory, for streams: what the encoders write to instead of a file.
struct StringOut {
  std::string* s;
  Status write(const void* d, size_t n) {
    s->append(static_cast<const char*>(d), n);
    return Status::Ok();
  }
  Status commit() { return Status::Ok(); }
};

template <class Out>
Status EncodeEvt2(const WriteInput& in, Out* f, const Progress& progress, int64_t* high_state) {
  const EventSpan& ev = in.events;
  std::vector<uint32_t> words;
  int64_t& current_high = *high_state;
  const auto time_high = [&](int64_t t) {
    const int64_t high = t >> 6;
    if (high != current_high) {
      words.push_back((0x8u << 28) | static_cast<uint32_t>(high & 0x0FFFFFFF));
      current_high = high;
    }
  };
  return EncodeInTimeOrder(
      in, &words, "writing EVT2", progress, f,
      [&](const Trigger& tr) {
        time_high(tr.t_us);
        words.push_back((0xAu << 28) | static_cast<uint32_t>(tr.t_us & 0x3F) << 22 |
                        static_cast<uint32_t>(tr.id & 0x1F) << 8 | (tr.value & 1u));
      },
      [&](size_t i) {
        const Event& e = ev[i];
        time_high(e.t_us);
        words.push_back(static_cast<uint32_t>(e.polarity ? 1 : 0) << 28 | static_cast<uint32_t>(e.t_us & 0x3F) << 22 |
                        static_cast<uint32_t>(e.x & 0x7FF) << 11 | static_cast<uint32_t>(e.y & 0x7FF));
        return i + 1;
      });
}

}  // namespace

Status RawCanHold(const std::string& encoding, int width, int height, const Event* first) {
  const std::string what = encoding == "evt3" ? "EVT 3.0" : "EVT 2.0";
  if (first && first->t_us < 0)
    return Status::InvalidArgument(what + " cannot hold negative timestamps (first event at t=" +
                                   std::to_string(first->t_us) + " us)");
  if (width > 2048 || height > 2048)
    return Status::InvalidArgument(what + " holds coordinates up to 2047; the sensor is " + std::to_string(width) +
                                   "x" + std::to_string(height));
  return Status::Ok();
}

Status WriteEvt2(const std::string& path, const WriteInput& given, const WriteOptions& options, const Progress& progress) {
  WriteInput copy;
  const WriteInput& in = WithTriggersInOrder(given, &copy);
  AtomicFile f(path, FileOptionsFor(options));
  SACCADE_RETURN_IF_ERROR(StartRaw(in, "evt2", &f));
  int64_t high = -1;
  return EncodeEvt2(in, &f, progress, &high);
}

namespace {

// EVT 3.0 words (16 bits, type in bits 15..12); see FORMATS.md and the decoder.
constexpr uint16_t kAddrY = 0x0, kAddrX = 0x2, kVectBaseX = 0x3, kVect12 = 0x4, kTimeLow = 0x6, kTimeHigh = 0x8,
                   kExtTrigger = 0xA;
inline uint16_t Word(uint16_t type, uint32_t payload) { return static_cast<uint16_t>(type << 12 | (payload & 0xFFF)); }

// Emits the words of an EVT 3.0 stream. The 24-bit time base wraps every 2^24 us;
// decoders count a wrap when TIME_HIGH drops by nearly its whole range (OpenEB's
// standalone decoder: by at least 4085 of 4096 steps), so TIME_HIGH never moves
// forward by more than 8 steps between two words: a gap in the data gets
// intermediate TIME_HIGH words (one per 32.8 ms of gap).
class Evt3Encoder {
 public:
  explicit Evt3Encoder(std::vector<uint16_t>* out) : out_(out) {}

  void time(int64_t t) {
    const int64_t high = t >> 12;
    if (high != high_) {
      if (high_ < 0) {
        high_ = 0;
        out_->push_back(Word(kTimeHigh, 0));
      }
      while (high - high_ > kMaxHighStep) {
        high_ += kMaxHighStep;
        out_->push_back(Word(kTimeHigh, static_cast<uint32_t>(high_)));
      }
      if (high != high_) {
        high_ = high;
        out_->push_back(Word(kTimeHigh, static_cast<uint32_t>(high_)));
      }
      low_ = -1;  // a TIME_HIGH sets the time to its base: say the low bits again
    }
    const int64_t low = t & 0xFFF;
    if (low != low_) {
      low_ = low;
      out_->push_back(Word(kTimeLow, static_cast<uint32_t>(low)));
    }
  }
  void row(uint16_t y) {
    if (y != y_) {
      y_ = y;
      out_->push_back(Word(kAddrY, y));
    }
  }
  void single(uint16_t x, bool on) { out_->push_back(Word(kAddrX, static_cast<uint32_t>(on) << 11 | (x & 0x7FF))); }
  // Events at base_x + i for each bit i of `mask` (12 bits), one polarity.
  void vector(uint16_t base_x, bool on, uint32_t mask) {
    out_->push_back(Word(kVectBaseX, static_cast<uint32_t>(on) << 11 | (base_x & 0x7FF)));
    out_->push_back(Word(kVect12, mask));
  }
  void trigger(uint8_t id, uint8_t value) { out_->push_back(Word(kExtTrigger, static_cast<uint32_t>(id & 0xF) << 8 | (value & 1))); }

 private:
  static constexpr int64_t kMaxHighStep = 8;
  std::vector<uint16_t>* out_;
  int64_t high_ = -1, low_ = -1;
  int y_ = -1;
};

template <class Out>
Status EncodeEvt3(const WriteInput& in, Out* f, const Progress& progress, Evt3Encoder& enc, std::vector<uint16_t>& words) {
  const EventSpan& ev = in.events;
  return EncodeInTimeOrder(
      in, &words, "writing EVT3", progress, f,
      [&](const Trigger& tr) {
        enc.time(tr.t_us);
        enc.trigger(tr.id, tr.value);
      },
      [&](size_t i) {
        const Event& e = ev[i];
        enc.time(e.t_us);
        enc.row(e.y);
        // A run of events at the same time, row and polarity with x rising inside
        // 12 columns goes into one vector (two words for up to 12 events); the run
        // keeps the events' order, so the file decodes to them one for one.
        size_t j = i + 1;
        uint32_t mask = 1;
        while (j < ev.size() && ev[j].t_us == e.t_us && ev[j].y == e.y && ev[j].polarity == e.polarity &&
               ev[j].x > ev[j - 1].x && ev[j].x < e.x + 12) {
          mask |= 1u << (ev[j].x - e.x);
          ++j;
        }
        if (j - i < 3) {
          enc.single(e.x, e.polarity > 0);
          return i + 1;
        }
        enc.vector(e.x, e.polarity > 0, mask);
        return j;
      });
}

}  // namespace

Status WriteEvt3(const std::string& path, const WriteInput& given, const WriteOptions& options, const Progress& progress) {
  WriteInput copy;
  const WriteInput& in = WithTriggersInOrder(given, &copy);
  AtomicFile f(path, FileOptionsFor(options));
  SACCADE_RETURN_IF_ERROR(StartRaw(in, "evt3", &f));
  std::vector<uint16_t> words;
  Evt3Encoder enc(&words);
  return EncodeEvt3(in, &f, progress, enc, words);
}

std::string RawStreamHeader(const WriteInput& in, const std::string& encoding) {
  return encoding == "evt3" ? HeaderFor(in, "3.0", "EVT3") : HeaderFor(in, "2.0", "EVT2");
}

struct RawWordEncoder::State {
  int64_t evt2_high = -1;
  std::vector<uint16_t> words16;
  Evt3Encoder evt3{&words16};
};

RawWordEncoder::RawWordEncoder(std::string encoding) : encoding_(std::move(encoding)), state_(new State) {}
RawWordEncoder::~RawWordEncoder() = default;

Status RawWordEncoder::encode(const WriteInput& given, std::string* out) {
  WriteInput copy;
  const WriteInput& in = WithTriggersInOrder(given, &copy);
  StringOut o{out};
  if (encoding_ == "evt3") {
    state_->words16.clear();
    return EncodeEvt3(in, &o, Progress(), state_->evt3, state_->words16);
  }
  if (encoding_ == "evt2") return EncodeEvt2(in, &o, Progress(), &state_->evt2_high);
  return Status::InvalidArgument("RAW encoding '" + encoding_ + "' cannot be written (evt2 or evt3)");
}

}  // namespace saccade::io
