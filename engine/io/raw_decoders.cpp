#include "engine/io/raw_decoders.h"

#include <cstring>
#include <string>

namespace saccade::io {

namespace {

std::string Where(uint64_t offset) { return "byte " + std::to_string(offset) + ": "; }

Status Backwards(uint64_t offset, const char* enc, int64_t t, int64_t last) {
  return Status::BadInput(Where(offset) + enc + " event at t=" + std::to_string(t) +
                          " us is older than the previous event at t=" + std::to_string(last) +
                          " us (time went backwards: damaged data?)");
}

Status Outside(uint64_t offset, const char* enc, int x, int y, int w, int h) {
  return Status::BadInput(Where(offset) + enc + " event at (" + std::to_string(x) + ", " + std::to_string(y) +
                          ") lies outside the " + std::to_string(w) + "x" + std::to_string(h) +
                          " sensor (wrong geometry, or damaged data; --size overrides the geometry)");
}

Status BadType(uint64_t offset, const char* enc, unsigned type) {
  char hex[8];
  std::snprintf(hex, sizeof(hex), "0x%X", type);
  return Status::BadInput(Where(offset) + enc + " word of type " + hex +
                          ", which the encoding does not define (damaged data, or not " + enc + ")");
}

// Bound checks against 0 disable themselves: an unsigned limit of 0 - 1 is max.
struct Bounds {
  uint32_t w, h;
  Bounds(int width, int height)
      : w(width > 0 ? static_cast<uint32_t>(width) : 0xFFFFFFFFu),
        h(height > 0 ? static_cast<uint32_t>(height) : 0xFFFFFFFFu) {}
  bool outside(uint32_t x, uint32_t y) const { return x >= w || y >= h; }
};

// EVT 2.x time: TIME_HIGH carries bits 33..6 of a 34-bit microsecond clock.
// OpenEB declares a wrap (add 2^34) when it falls by nearly the whole range.
struct TimeHigh34 {
  static constexpr int64_t kMaxTimestamp = ((int64_t{1} << 28) - 1) << 6;
  bool valid = false;
  int64_t base = 0;  // time of the current TIME_HIGH, wraps included
  void set(uint32_t t_msb) {
    const int64_t high = static_cast<int64_t>(t_msb & 0x0FFFFFFF) << 6;
    if (valid && prev_ - high >= kMaxTimestamp - 10000) wraps_ += int64_t{1} << 34;
    prev_ = high;
    base = wraps_ + high;
    valid = true;
  }

 private:
  int64_t prev_ = 0, wraps_ = 0;
};

// ---------------------------------------------------------------- EVT 2.0
class Evt2Decoder final : public RawDecoder {
 public:
  Evt2Decoder(int w, int h) : bounds_(w, h), width_(w), height_(h) {}
  size_t word_bytes() const override { return 4; }

  Status decode(const uint8_t* data, size_t n, uint64_t off, EventBatch& batch) override {
    const size_t words = n / 4;
    size_t i = 0;
    while (i < words) {
      if (batch.room() == 0) SACCADE_RETURN_IF_ERROR(batch.flush());
      Event* out = batch.tail();
      const size_t room = batch.room();
      size_t k = 0;
      for (; i < words && k < room; ++i) {
        uint32_t w;
        std::memcpy(&w, data + 4 * i, 4);
        const uint32_t type = w >> 28;
        if (type <= 1) {
          if (!time_.valid) continue;
          const int64_t t = time_.base + ((w >> 22) & 0x3F);
          const uint32_t x = (w >> 11) & 0x7FF, y = w & 0x7FF;
          if (t < last_t_) return fail(batch, k, Backwards(off + 4 * i, "EVT2", t, last_t_));
          if (bounds_.outside(x, y)) return fail(batch, k, Outside(off + 4 * i, "EVT2", x, y, width_, height_));
          last_t_ = t;
          out[k++] = Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), static_cast<int8_t>(type));
        } else if (type == 0x8) {
          time_.set(w);
        } else if (type == 0xA) {
          if (!time_.valid) continue;
          Trigger tr;
          tr.t_us = time_.base + ((w >> 22) & 0x3F);
          tr.id = static_cast<uint8_t>((w >> 8) & 0x1F);
          tr.value = static_cast<uint8_t>(w & 1);
          triggers.push_back(tr);
        } else if (type == 0xD || type == 0xE || type == 0xF) {
          ++skipped_words;  // IMU, monitoring and their continuation words
        } else {
          return fail(batch, k, BadType(off + 4 * i, "EVT2", type));
        }
      }
      batch.commit(k);
    }
    return Status::Ok();
  }

 private:
  static Status fail(EventBatch& batch, size_t k, Status st) {
    batch.commit(k);
    return st;
  }
  Bounds bounds_;
  int width_, height_;
  TimeHigh34 time_;
  int64_t last_t_ = INT64_MIN;
};

// ---------------------------------------------------------------- EVT 2.1
class Evt21Decoder final : public RawDecoder {
 public:
  Evt21Decoder(int w, int h, bool legacy) : bounds_(w, h), width_(w), height_(h), legacy_(legacy) {}
  size_t word_bytes() const override { return 8; }

  Status decode(const uint8_t* data, size_t n, uint64_t off, EventBatch& batch) override {
    const size_t words = n / 8;
    for (size_t i = 0; i < words; ++i) {
      uint64_t w;
      if (legacy_) {
        uint32_t first, second;  // the IMX636 sends the half holding the type first
        std::memcpy(&first, data + 8 * i, 4);
        std::memcpy(&second, data + 8 * i + 4, 4);
        w = (static_cast<uint64_t>(first) << 32) | second;
      } else {
        std::memcpy(&w, data + 8 * i, 8);
      }
      const uint32_t type = static_cast<uint32_t>(w >> 60);
      if (type <= 1) {
        if (!time_.valid) continue;
        const int64_t t = time_.base + static_cast<int64_t>((w >> 54) & 0x3F);
        const uint32_t y = static_cast<uint32_t>((w >> 32) & 0x7FF);
        const uint32_t x0 = static_cast<uint32_t>((w >> 43) & 0x7FF);
        uint32_t valid = static_cast<uint32_t>(w);
        if (t < last_t_) return Backwards(off + 8 * i, "EVT2.1", t, last_t_);
        last_t_ = t;
        if (batch.room() < 32) SACCADE_RETURN_IF_ERROR(batch.flush());
        while (valid) {
          const uint32_t x = x0 + static_cast<uint32_t>(__builtin_ctz(valid));
          valid &= valid - 1;
          if (bounds_.outside(x, y)) return Outside(off + 8 * i, "EVT2.1", x, y, width_, height_);
          batch.push(Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), static_cast<int8_t>(type)));
        }
      } else if (type == 0x8) {
        time_.set(static_cast<uint32_t>(w >> 32));
      } else if (type == 0xA) {
        if (!time_.valid) continue;
        Trigger tr;
        tr.t_us = time_.base + static_cast<int64_t>((w >> 54) & 0x3F);
        tr.id = static_cast<uint8_t>((w >> 40) & 0x1F);
        tr.value = static_cast<uint8_t>((w >> 32) & 1);
        triggers.push_back(tr);
      } else if (type == 0xE || type == 0xF || type == 0xD) {
        ++skipped_words;
      } else {
        return BadType(off + 8 * i, "EVT2.1", type);
      }
    }
    return Status::Ok();
  }

 private:
  Bounds bounds_;
  int width_, height_;
  bool legacy_;
  TimeHigh34 time_;
  int64_t last_t_ = INT64_MIN;
};

// ---------------------------------------------------------------- EVT 3.0
class Evt3Decoder final : public RawDecoder {
 public:
  // `time_high_restarts_low`: a changed TIME_HIGH starts its 4096 us at time-low 0,
  // as OpenEB's decoders read it (files Saccade writes). Without it, time-low
  // keeps its value across TIME_HIGH words and a smaller one carries a step: the
  // reading that decodes the public EVT 3.0 sample as its reference does.
  Evt3Decoder(int w, int h, bool time_high_restarts_low)
      : bounds_(w, h), width_(w), height_(h), restart_low_(time_high_restarts_low) {}
  size_t word_bytes() const override { return 2; }

  Status decode(const uint8_t* data, size_t n, uint64_t off, EventBatch& batch) override {
    const size_t words = n / 2;
    for (size_t i = 0; i < words; ++i) {
      uint16_t w;
      std::memcpy(&w, data + 2 * i, 2);
      const uint32_t type = w >> 12;
      if (!have_time_ && type != 0x8) continue;  // nothing is timed before the first TIME_HIGH
      switch (type) {
        case 0x0:  // EVT_ADDR_Y
          y_ = w & 0x7FF;
          break;
        case 0x2: {  // EVT_ADDR_X: one event
          const uint32_t x = w & 0x7FF;
          const int64_t t = now();
          if (t < last_t_) return Backwards(off + 2 * i, "EVT3", t, last_t_);
          if (bounds_.outside(x, y_)) return Outside(off + 2 * i, "EVT3", x, y_, width_, height_);
          last_t_ = t;
          if (batch.room() == 0) SACCADE_RETURN_IF_ERROR(batch.flush());
          batch.push(Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y_), static_cast<int8_t>((w >> 11) & 1)));
          break;
        }
        case 0x3:  // VECT_BASE_X
          base_x_ = w & 0x7FF;
          pol_ = static_cast<int8_t>((w >> 11) & 1);
          break;
        case 0x4:    // VECT_12
        case 0x5: {  // VECT_8
          const uint32_t span = type == 0x4 ? 12 : 8;
          uint32_t valid = w & (type == 0x4 ? 0xFFF : 0xFF);
          const int64_t t = now();
          if (t < last_t_) return Backwards(off + 2 * i, "EVT3", t, last_t_);
          last_t_ = t;
          if (batch.room() < 12) SACCADE_RETURN_IF_ERROR(batch.flush());
          while (valid) {
            const uint32_t x = base_x_ + static_cast<uint32_t>(__builtin_ctz(valid));
            valid &= valid - 1;
            if (bounds_.outside(x, y_)) return Outside(off + 2 * i, "EVT3", x, y_, width_, height_);
            batch.push(Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y_), pol_));
          }
          base_x_ += span;
          break;
        }
        case 0x6: {  // EVT_TIME_LOW
          // A time-low below the previous one means the 12-bit counter wrapped: carry
          // into the high part. This keeps time monotonic and decodes the public
          // sample exactly as its reference decode (expelliarmus) does.
          const uint32_t low = w & 0xFFF;
          if (low < t_low_) time_base_ += 4096;
          t_low_ = low;
          break;
        }
        case 0x8: {  // EVT_TIME_HIGH
          const uint32_t high = w & 0xFFF;
          if (restart_low_ && (!have_time_ || high != t_high_)) t_low_ = 0;
          if (!have_time_) {
            time_base_ = static_cast<int64_t>(high) << 12;
          } else {
            // Advance by the step, modulo the 24-bit wrap; a small step back is a
            // glitch and is ignored rather than moving time backwards.
            const uint32_t step = (high - t_high_) & 0xFFF;
            if (step < 2048) time_base_ += static_cast<int64_t>(step) << 12;
            else ++time_high_glitches;
          }
          t_high_ = high;
          have_time_ = true;
          break;
        }
        case 0xA: {  // EXT_TRIGGER
          Trigger tr;
          tr.t_us = now();
          tr.id = static_cast<uint8_t>((w >> 8) & 0xF);
          tr.value = static_cast<uint8_t>(w & 1);
          triggers.push_back(tr);
          break;
        }
        case 0x7:
        case 0xD:
        case 0xE:
        case 0xF:
          ++skipped_words;  // continuation, IMU and monitoring words
          break;
        default:
          return BadType(off + 2 * i, "EVT3", type);
      }
    }
    return Status::Ok();
  }

 private:
  int64_t now() const { return time_base_ + t_low_; }
  Bounds bounds_;
  int width_, height_;
  bool have_time_ = false;
  uint32_t t_high_ = 0, t_low_ = 0, y_ = 0, base_x_ = 0;
  int8_t pol_ = 0;
  bool restart_low_ = false;
  int64_t time_base_ = 0;  // time of the current TIME_HIGH, with every carry and wrap
  int64_t last_t_ = INT64_MIN;
};

}  // namespace

std::unique_ptr<RawDecoder> MakeRawDecoder(RawEncoding encoding, int width, int height, bool time_high_restarts_low) {
  switch (encoding) {
    case RawEncoding::kEvt2: return std::make_unique<Evt2Decoder>(width, height);
    case RawEncoding::kEvt21: return std::make_unique<Evt21Decoder>(width, height, false);
    case RawEncoding::kEvt21Legacy: return std::make_unique<Evt21Decoder>(width, height, true);
    case RawEncoding::kEvt3: return std::make_unique<Evt3Decoder>(width, height, time_high_restarts_low);
    case RawEncoding::kUnknown: break;
  }
  return nullptr;
}

}  // namespace saccade::io
