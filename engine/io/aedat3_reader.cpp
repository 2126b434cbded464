// cAER / early DV AEDAT 3.x: "#" header lines from "#!AER-DAT3.1" to
// "#!END-HEADER", then packets, little-endian. A packet is a 28-byte header
// {int16 type, int16 source, int32 event size, int32 timestamp offset, int32
// timestamp overflow, int32 capacity, int32 number, int32 valid} and capacity x
// size bytes of events (libcaer's events/common.h). Timestamps are int32 us with
// the packet's overflow count above bit 31. Every event's bit 0 says it is valid.
//   polarity (1, 8 bytes): uint32 data (bit 1 polarity, bits 2-16 y, bits 17-31 x), int32 t
//   special (0, 8 bytes):  uint32 data (bits 1-7 type, bits 8-31 payload), int32 t;
//                          types 2 / 3 / 4 are external input rising / falling / pulse
//   IMU6 (3, 36 bytes):    uint32 info, int32 t, accel x y z (g), gyro x y z (deg/s), temperature (C)
//   frame (2): counted and skipped.
// Coordinates are libcaer's top-left image frame. Only the first polarity
// source's events are read; packets of other sources are counted.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/io/aedat_legacy.h"
#include "engine/io/reader.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

constexpr size_t kPacketHeaderBytes = 28;
constexpr double kGravity = 9.80665;
constexpr double kDegToRad = M_PI / 180.0;

template <class T>
T Load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

struct PacketHeader {
  int16_t type = 0, source = 0;
  int32_t size = 0, ts_offset = 0, ts_overflow = 0, capacity = 0, number = 0, valid = 0;
};

class Aedat3Reader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    auto file = MapInput(path);
    if (!file.ok()) return file.status();
    std::unique_ptr<Aedat3Reader> r(new Aedat3Reader());
    r->file_ = *file;
    r->opts_ = opts;
    SACCADE_RETURN_IF_ERROR(r->read_header(path));
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const uint8_t* d = file_->data();
    const size_t size = file_->size();
    const uint32_t w = info_.width > 0 ? info_.width : 0x8000u, h = info_.height > 0 ? info_.height : 0x8000u;
    EventBatch batch(&sink);
    std::vector<Trigger> triggers;
    std::vector<ImuSample> imu;
    uint64_t frames = 0, invalid = 0, other_packets = 0, other_sources = 0, specials = 0;
    int event_source = -1;
    int64_t last_t = INT64_MIN;
    Status damage;
    size_t pos = header_.data_offset;
    while (pos < size && damage.ok()) {
      const size_t at = pos;
      const auto bad = [&](const std::string& what) {
        return Status::BadInput("byte " + std::to_string(at) + ": packet: " + what);
      };
      if (size - pos < kPacketHeaderBytes) {
        damage = bad("file ends inside a 28-byte packet header (" + std::to_string(size - pos) +
                     " bytes left): truncated?");
        break;
      }
      PacketHeader ph;
      ph.type = Load<int16_t>(d + pos);
      ph.source = Load<int16_t>(d + pos + 2);
      ph.size = Load<int32_t>(d + pos + 4);
      ph.ts_offset = Load<int32_t>(d + pos + 8);
      ph.ts_overflow = Load<int32_t>(d + pos + 12);
      ph.capacity = Load<int32_t>(d + pos + 16);
      ph.number = Load<int32_t>(d + pos + 20);
      ph.valid = Load<int32_t>(d + pos + 24);
      if (ph.size <= 0 || ph.capacity < 0 || ph.number < 0 || ph.number > ph.capacity || ph.ts_overflow < 0 ||
          ph.ts_offset < 0 || ph.ts_offset + 4 > ph.size) {
        damage = bad("inconsistent header (type " + std::to_string(ph.type) + ", event size " + std::to_string(ph.size) +
                     ", timestamp offset " + std::to_string(ph.ts_offset) + ", capacity " +
                     std::to_string(ph.capacity) + ", number " + std::to_string(ph.number) + ")");
        break;
      }
      const uint64_t body = uint64_t(ph.size) * uint64_t(ph.capacity);
      if (body > size - pos - kPacketHeaderBytes) {
        damage = bad("its " + std::to_string(ph.capacity) + " events of " + std::to_string(ph.size) +
                     " bytes run past the end of the file: truncated?");
        break;
      }
      const uint8_t* ev = d + pos + kPacketHeaderBytes;
      pos += kPacketHeaderBytes + body;
      const int64_t high = int64_t{ph.ts_overflow} << 31;
      const auto time_of = [&](const uint8_t* e) { return high + Load<int32_t>(e + ph.ts_offset); };
      const auto need_size = [&](int32_t s, const char* kind) {
        if (ph.size == s && ph.ts_offset == 4) return true;
        damage = bad(std::string(kind) + " events are " + std::to_string(s) + " bytes with the timestamp at byte 4, not " +
                     std::to_string(ph.size) + " / " + std::to_string(ph.ts_offset));
        return false;
      };
      switch (ph.type) {
        case 1: {  // polarity
          if (!need_size(8, "polarity")) break;
          if (event_source < 0) event_source = ph.source;
          if (ph.source != event_source) {
            ++other_sources;
            break;
          }
          for (int32_t i = 0; i < ph.number; ++i) {
            const uint8_t* e = ev + 8 * size_t(i);
            const uint32_t data = Load<uint32_t>(e);
            if (!(data & 1u)) {
              ++invalid;
              continue;
            }
            const int64_t t = time_of(e);
            const uint32_t y = (data >> 2) & 0x7FFFu, x = (data >> 17) & 0x7FFFu;
            const size_t off = static_cast<size_t>(e - d);
            if (t < last_t) {
              damage = Status::BadInput("byte " + std::to_string(off) + ": polarity event at t=" + std::to_string(t) +
                                        " us is older than the previous one at t=" + std::to_string(last_t) + " us");
              break;
            }
            if (x >= w || y >= h) {
              damage = Status::BadInput("byte " + std::to_string(off) + ": polarity event at (" + std::to_string(x) +
                                        ", " + std::to_string(y) + ") lies outside the " + std::to_string(info_.width) +
                                        "x" + std::to_string(info_.height) + " sensor");
              break;
            }
            last_t = t;
            if (batch.room() == 0) {
              SACCADE_RETURN_IF_ERROR(batch.flush());
              if (!progress.report(double(at) / double(size), "decoding")) return CancelledReading(info_.path);
            }
            batch.push(Event(t, uint16_t(x), uint16_t(y), int8_t((data >> 1) & 1u)));
          }
          break;
        }
        case 0: {  // special
          if (!need_size(8, "special")) break;
          for (int32_t i = 0; i < ph.number; ++i) {
            const uint8_t* e = ev + 8 * size_t(i);
            const uint32_t data = Load<uint32_t>(e);
            if (!(data & 1u)) continue;
            const uint32_t type = (data >> 1) & 0x7Fu;
            if (type < 2 || type > 4) {
              ++specials;
              continue;
            }
            Trigger tr;
            tr.t_us = time_of(e);
            tr.id = static_cast<uint8_t>(type);
            tr.value = type == 3 ? 0 : 1;
            triggers.push_back(tr);
          }
          break;
        }
        case 3: {  // IMU6
          if (!need_size(36, "IMU6")) break;
          for (int32_t i = 0; i < ph.number; ++i) {
            const uint8_t* e = ev + 36 * size_t(i);
            if (!(Load<uint32_t>(e) & 1u)) continue;
            ImuSample s;
            s.t_us = time_of(e);
            for (int k = 0; k < 3; ++k) {
              s.accel_m_s2[k] = static_cast<float>(Load<float>(e + 8 + 4 * k) * kGravity);
              s.gyro_rad_s[k] = static_cast<float>(Load<float>(e + 20 + 4 * k) * kDegToRad);
            }
            s.temperature_c = Load<float>(e + 32);
            imu.push_back(s);
          }
          break;
        }
        case 2:
          frames += static_cast<uint64_t>(ph.valid > 0 ? ph.valid : 0);
          break;
        default:
          ++other_packets;
      }
    }
    if (frames) info_.metadata["frames_skipped"] = std::to_string(frames);
    if (invalid) info_.metadata["invalid_events_skipped"] = std::to_string(invalid);
    if (other_packets) info_.metadata["other_packets_skipped"] = std::to_string(other_packets);
    if (other_sources) info_.metadata["other_source_packets_skipped"] = std::to_string(other_sources);
    if (specials) info_.metadata["special_events_skipped"] = std::to_string(specials);
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    SACCADE_RETURN_IF_ERROR(batch.flush());
    const auto by_time = [](const auto& a, const auto& b) { return a.t_us < b.t_us; };
    std::stable_sort(triggers.begin(), triggers.end(), by_time);
    std::stable_sort(imu.begin(), imu.end(), by_time);
    SACCADE_RETURN_IF_ERROR(sink.on_triggers(triggers.data(), triggers.size()));
    return sink.on_imu(imu.data(), imu.size());
  }

 private:
  Aedat3Reader() = default;

  Status read_header(const std::string& path) {
    header_ = ParseAedatTextHeader(file_->data(), file_->size());
    if (header_.version.rfind("3.", 0) != 0)
      return Status::BadInput(path + ": byte 0: not an AEDAT 3.x file (its first line is not #!AER-DAT3.x)");
    if (!header_.closed)
      return Status::BadInput(path + ": byte " + std::to_string(header_.data_offset) +
                              ": the AEDAT 3 header has no #!END-HEADER line");
    info_.path = path;
    info_.format = "aedat3";
    info_.metadata["version"] = header_.version;
    for (const std::string& l : header_.lines)
      if (l.rfind("Start-Time:", 0) == 0) {
        const size_t b = l.find_first_not_of(' ', 11);
        if (b != std::string::npos) info_.metadata["date"] = l.substr(b);
      }
    const JaerChip chip = ChipFromHeader(header_);
    if (!chip.name.empty()) info_.metadata["chip"] = chip.name;
    info_.width = chip.width;
    info_.height = chip.height;
    if (opts_.width > 0) info_.width = opts_.width, info_.height = opts_.height;
    return Status::Ok();
  }

  std::shared_ptr<const MappedFile> file_;
  ReadOptions opts_;
  AedatTextHeader header_;
};

}  // namespace

ReaderFormat Aedat3ReaderFormat() {
  ReaderFormat f;
  f.name = "aedat3";
  f.description = "cAER / DV AEDAT 3.x (polarity, IMU6 and special packets; frames counted)";
  f.extensions = {".aedat", ".aedat3"};
  f.sniff = [](const std::string& head) { return HasAedatMagic(head, '3'); };
  f.create = Aedat3Reader::Create;
  return f;
}

}  // namespace saccade::io
