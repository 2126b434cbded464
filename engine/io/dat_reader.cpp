// Prophesee DAT files: "% key value" header, two bytes (event type, event size),
// then fixed-size records. CD records (type 0 or 12) are 8 bytes: uint32 t, then
// uint32 with x in bits 13..0, y in 27..14, polarity in bit 28.
#include <algorithm>
#include <cstring>

#include "engine/io/raw_header.h"
#include "engine/io/reader.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

bool LooksLikeDat(const RawHeader& h, const uint8_t* data, size_t size) {
  if (h.data_offset == 0 || h.encoding != RawEncoding::kUnknown || h.data_offset + 2 > size) return false;
  const uint8_t type = data[h.data_offset], esize = data[h.data_offset + 1];
  return ((type == 0 || type == 12) && esize == 8) || (type == 14 && esize >= 12) || type == 40;
}

int KeyInt(const RawHeader& h, const char* key) {
  auto it = h.keys.find(key);
  return it == h.keys.end() ? 0 : std::atoi(it->second.c_str());
}

class DatReader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    auto file = MapInput(path);
    if (!file.ok()) return file.status();
    std::unique_ptr<DatReader> r(new DatReader());
    r->file_ = *file;
    r->opts_ = opts;
    const uint8_t* data = r->file_->data();
    const size_t size = r->file_->size();
    r->header_ = ParseRawHeader(data, size);
    const RawHeader& h = r->header_;
    if (h.data_offset + 2 > size)
      return Status::BadInput(path + ": byte " + std::to_string(h.data_offset) +
                              ": DAT file ends before its event type and size bytes");
    r->type_ = data[h.data_offset];
    r->record_bytes_ = data[h.data_offset + 1];
    if (!((r->type_ == 0 || r->type_ == 12) && r->record_bytes_ == 8)) {
      return Status::Unsupported(path + ": byte " + std::to_string(h.data_offset) + ": DAT event type " +
                                 std::to_string(r->type_) + " with " + std::to_string(r->record_bytes_) +
                                 "-byte records holds no CD events (only types 0 and 12 do)");
    }
    SourceInfo& info = r->info_;
    info.path = path;
    info.format = "dat";
    info.metadata = h.keys;
    info.metadata["event_type"] = std::to_string(r->type_);
    if (opts.width > 0) {
      info.width = opts.width;
      info.height = opts.height;
    } else {
      info.width = KeyInt(h, "Width");
      info.height = KeyInt(h, "Height");
      if (info.width <= 0 || info.height <= 0) info.width = info.height = 0;  // inferred after decoding
    }
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const uint8_t* data = file_->data();
    const size_t begin = header_.data_offset + 2, end = file_->size();
    const size_t records = (end - begin) / 8;
    const uint32_t w = info_.width > 0 ? static_cast<uint32_t>(info_.width) : 0xFFFFFFFFu;
    const uint32_t h = info_.height > 0 ? static_cast<uint32_t>(info_.height) : 0xFFFFFFFFu;
    EventBatch batch(&sink);
    int64_t wraps = 0, last_t = INT64_MIN;
    uint32_t prev_raw = 0;
    Status damage;
    for (size_t i = 0; i < records; ++i) {
      uint32_t t32, d;
      std::memcpy(&t32, data + begin + 8 * i, 4);
      std::memcpy(&d, data + begin + 8 * i + 4, 4);
      // 32-bit microseconds wrap after 71.6 minutes: a huge drop is a wrap.
      if (i > 0 && t32 < prev_raw && prev_raw - t32 > 0x80000000u) wraps += int64_t{1} << 32;
      prev_raw = t32;
      const int64_t t = wraps + t32;
      const uint32_t x = d & 0x3FFF, y = (d >> 14) & 0x3FFF;
      const size_t off = begin + 8 * i;
      if (t < last_t) {
        damage = Status::BadInput("byte " + std::to_string(off) + ": record " + std::to_string(i) + " at t=" +
                                  std::to_string(t) + " us is older than the previous one at t=" +
                                  std::to_string(last_t) + " us");
        break;
      }
      if (x >= w || y >= h) {
        damage = Status::BadInput("byte " + std::to_string(off) + ": record " + std::to_string(i) + " at (" +
                                  std::to_string(x) + ", " + std::to_string(y) + ") lies outside the " +
                                  std::to_string(info_.width) + "x" + std::to_string(info_.height) + " sensor");
        break;
      }
      last_t = t;
      if (batch.room() == 0) {
        SACCADE_RETURN_IF_ERROR(batch.flush());
        if (!progress.report(static_cast<double>(i) / records, "decoding")) return CancelledReading(info_.path);
      }
      batch.push(Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), static_cast<int8_t>((d >> 28) & 1)));
    }
    if (damage.ok() && (end - begin) % 8 != 0) {
      damage = Status::BadInput("byte " + std::to_string(begin + records * 8) + ": file ends inside an 8-byte record (" +
                                std::to_string((end - begin) % 8) + " trailing bytes): truncated?");
    }
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    return batch.flush();
  }

 private:
  DatReader() = default;
  std::shared_ptr<const MappedFile> file_;
  ReadOptions opts_;
  RawHeader header_;
  uint8_t type_ = 0, record_bytes_ = 0;
};

}  // namespace

ReaderFormat DatReaderFormat() {
  ReaderFormat f;
  f.name = "dat";
  f.description = "Prophesee DAT (CD events)";
  f.extensions = {".dat"};
  f.sniff = [](const std::string& head) {
    const auto* d = reinterpret_cast<const uint8_t*>(head.data());
    return LooksLikeDat(ParseRawHeader(d, head.size()), d, head.size());
  };
  f.create = DatReader::Create;
  return f;
}

}  // namespace saccade::io
