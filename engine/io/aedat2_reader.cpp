// jAER AEDAT 2.0: "#" header lines (the first "#!AER-DAT2.0"), then big-endian
// records of int32 address + int32 timestamp (1 us tick, wrapping at 2^32).
// Address layouts (jAER's extractors):
//   DVS128: bit 0 polarity (1 = ON), bits 1-7 x, bits 8-14 y, bit 15 external event.
//   DAVIS:  bit 31 clear: bits 12-21 x, bits 22-30 y, bit 11 polarity, bit 10 an
//           external input event; bit 31 set: an APS sample (read cycle in bits
//           10-11) or, with bits 10-11 both set, an IMU word.
// APS samples and IMU words are skipped and counted in info.metadata; external
// events become triggers (id 0, value 1). Coordinates follow aedat_legacy.h.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "engine/io/aedat_legacy.h"
#include "engine/io/reader.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

uint32_t BigEndian32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

constexpr uint32_t kDavisApsFlag = 0x80000000u;
constexpr uint32_t kDavisImuCycle = 0xC00u;  // read cycle bits 10-11 both set
constexpr uint32_t kDavisExternal = 1u << 10;

std::string Hex(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x", v);
  return b;
}

}  // namespace

Status Aedat2RecordDecoder::decode(const uint8_t* data, size_t n, uint64_t file_offset, EventBatch& batch) {
  const uint32_t w = static_cast<uint32_t>(width_), h = static_cast<uint32_t>(height_);
  const bool dvs128 = layout_ == JaerLayout::kDvs128;
  for (size_t k = 0; k + 8 <= n; k += 8, ++records_) {
    const uint64_t off = file_offset + k;
    const uint64_t i = records_;
    const uint32_t a = BigEndian32(data + k), t32 = BigEndian32(data + k + 4);
    if (!dvs128 && (a & kDavisApsFlag)) {  // APS and IMU words carry their own clocks: not ordered with the DVS
      ++((a & kDavisImuCycle) == kDavisImuCycle ? imu_words : aps);
      continue;
    }
    if (any_ && t32 < prev_raw_ && prev_raw_ - t32 > 0x80000000u) wraps_ += int64_t{1} << 32;
    prev_raw_ = t32;
    any_ = true;
    const int64_t t = wraps_ + t32;
    if (t < last_t_)
      return Status::BadInput("byte " + std::to_string(off) + ": record " + std::to_string(i) + " at t=" +
                              std::to_string(t) + " us is older than the previous event at t=" +
                              std::to_string(last_t_) + " us");
    last_t_ = t;
    const bool external = dvs128 ? (a & 0x8000u) != 0 : (a & kDavisExternal) != 0;
    if (external) {
      Trigger tr;
      tr.t_us = t;
      tr.value = 1;
      triggers.push_back(tr);
      continue;
    }
    uint32_t x, y;
    int8_t p;
    if (dvs128) {
      if (a > 0xFFFFu)
        return Status::BadInput("byte " + std::to_string(off) + ": record " + std::to_string(i) + ": address 0x" +
                                Hex(a) + " has bits above 15, which a DVS128 address has not");
      x = 127u - ((a >> 1) & 0x7Fu);
      y = 127u - ((a >> 8) & 0x7Fu);
      p = static_cast<int8_t>(a & 1u);
    } else {
      const uint32_t rx = (a >> 12) & 0x3FFu, ry = (a >> 22) & 0x1FFu;
      if (rx >= w || ry >= h)
        return Status::BadInput("byte " + std::to_string(off) + ": record " + std::to_string(i) + " at (" +
                                std::to_string(rx) + ", " + std::to_string(ry) + ") lies outside the " +
                                std::to_string(w) + "x" + std::to_string(h) + " sensor");
      x = rx;
      y = h - 1 - ry;
      p = static_cast<int8_t>((a >> 11) & 1u);
    }
    if (batch.room() == 0) SACCADE_RETURN_IF_ERROR(batch.flush());
    batch.push(Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), p));
  }
  return Status::Ok();
}

namespace {

class Aedat2Reader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    auto file = MapInput(path);
    if (!file.ok()) return file.status();
    std::unique_ptr<Aedat2Reader> r(new Aedat2Reader());
    r->file_ = *file;
    r->opts_ = opts;
    SACCADE_RETURN_IF_ERROR(r->read_header(path));
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const uint8_t* data = file_->data();
    const size_t begin = header_.data_offset, end = file_->size();
    Aedat2RecordDecoder dec(layout_, info_.width, info_.height);
    EventBatch batch(&sink);
    Status damage;
    constexpr size_t kChunk = 8 << 20;
    size_t pos = begin;
    while (pos + 8 <= end) {
      const size_t n = std::min(kChunk, (end - pos) / 8 * 8);
      damage = dec.decode(data + pos, n, pos, batch);
      if (!damage.ok()) break;
      pos += n;
      if (!progress.report(static_cast<double>(pos - begin) / std::max<size_t>(1, end - begin), "decoding"))
        return CancelledReading(info_.path);
    }
    if (damage.ok() && pos < end)
      damage = Status::BadInput("byte " + std::to_string(pos) + ": file ends inside an 8-byte record (" +
                                std::to_string(end - pos) + " trailing bytes): truncated?");
    if (dec.aps) info_.metadata["aps_samples_skipped"] = std::to_string(dec.aps);
    if (dec.imu_words) info_.metadata["imu_words_skipped"] = std::to_string(dec.imu_words);
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    SACCADE_RETURN_IF_ERROR(batch.flush());
    return sink.on_triggers(dec.triggers.data(), dec.triggers.size());
  }

 private:
  Aedat2Reader() = default;

  Status read_header(const std::string& path) {
    const uint8_t* data = file_->data();
    const size_t size = file_->size();
    header_ = ParseAedatTextHeader(data, size);
    if (header_.version != "2.0")
      return Status::BadInput(path + ": byte 0: not a jAER AEDAT 2.0 file (its first line is not #!AER-DAT2.0)");
    info_.path = path;
    info_.format = "aedat2";
    for (size_t i = 1; i < header_.lines.size() && i < 64; ++i) {
      const std::string& l = header_.lines[i];
      if (l.rfind(" created ", 0) == 0) info_.metadata["date"] = l.substr(9);
    }
    const JaerChip chip = ChipFromHeader(header_);
    if (!chip.name.empty()) info_.metadata["chip"] = chip.name;
    layout_ = chip.layout;
    info_.width = chip.width;
    info_.height = chip.height;
    if (opts_.width > 0) {
      info_.width = opts_.width;
      info_.height = opts_.height;
      if (layout_ == JaerLayout::kUnknown)
        layout_ = opts_.width == 128 && opts_.height == 128 && MaxAddress() <= 0xFFFFu ? JaerLayout::kDvs128
                                                                                      : JaerLayout::kDavis;
    }
    if (layout_ == JaerLayout::kUnknown) {
      // No chip class: jAER's oldest files are DVS128 recordings, whose addresses fit in 16 bits.
      if (!chip.name.empty())
        return Status::BadInput(path + ": chip class '" + chip.name +
                                "' is not one Saccade knows the sensor of: give --size WIDTHxHEIGHT");
      if (MaxAddress() > 0xFFFFu)
        return Status::BadInput(path + ": the header names no chip class and the addresses are not a DVS128's: give "
                                       "--size WIDTHxHEIGHT (a DAVIS240 is 240x180, a DAVIS346 346x260)");
      layout_ = JaerLayout::kDvs128;
      info_.width = info_.height = 128;
      info_.metadata["chip"] = "DVS128 (no chip class in the header; 16-bit addresses)";
    }
    if (layout_ == JaerLayout::kDvs128 && (info_.width != 128 || info_.height != 128))
      return Status::InvalidArgument(path + ": a DVS128 recording is 128x128, not " + std::to_string(info_.width) +
                                     "x" + std::to_string(info_.height));
    info_.metadata["address_layout"] = layout_ == JaerLayout::kDvs128 ? "dvs128" : "davis";
    return Status::Ok();
  }

  uint32_t MaxAddress() const {
    const uint8_t* data = file_->data();
    uint32_t m = 0;
    for (size_t off = header_.data_offset; off + 8 <= file_->size(); off += 8) m = std::max(m, BigEndian32(data + off));
    return m;
  }

  std::shared_ptr<const MappedFile> file_;
  ReadOptions opts_;
  AedatTextHeader header_;
  JaerLayout layout_ = JaerLayout::kUnknown;
};

}  // namespace

ReaderFormat Aedat2ReaderFormat() {
  ReaderFormat f;
  f.name = "aedat2";
  f.description = "jAER AEDAT 2.0 (DVS128, DAVIS240/346 DVS events; external events as triggers)";
  f.extensions = {".aedat", ".aedat2"};
  f.sniff = [](const std::string& head) { return HasAedatMagic(head, '2'); };
  f.create = Aedat2Reader::Create;
  return f;
}

}  // namespace saccade::io
