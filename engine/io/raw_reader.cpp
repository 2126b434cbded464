// Prophesee RAW files (EVT 2.0, 2.1, 3.0): header, geometry rules, chunked decode.
#include <algorithm>

#include "engine/io/raw_decoders.h"
#include "engine/io/raw_header.h"
#include "engine/io/reader.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

Status RawInfoFromHeader(const RawHeader& h, const ReadOptions& opts, const std::string& path, RawEncoding* encoding,
                         SourceInfo* out) {
  RawEncoding enc = h.encoding;
  if (opts.format == "evt2") enc = RawEncoding::kEvt2;
  if (opts.format == "evt21") enc = RawEncoding::kEvt21;
  if (opts.format == "evt21-legacy") enc = RawEncoding::kEvt21Legacy;
  if (opts.format == "evt3") enc = RawEncoding::kEvt3;
  if (enc == RawEncoding::kUnknown) {
    return Status::BadInput(path + ": RAW header (" + std::to_string(h.data_offset) +
                            " bytes) has no 'evt' or 'format' key naming the encoding; pass "
                            "--format evt2, evt21 or evt3");
  }
  *encoding = enc;
  SourceInfo& info = *out;
  info.path = path;
  info.format = RawEncodingName(enc);
  info.metadata = h.keys;
  info.metadata["header_bytes"] = std::to_string(h.data_offset);
  if (opts.width > 0) {
    info.width = opts.width;
    info.height = opts.height;
  } else if (h.width > 0) {
    info.width = h.width;
    info.height = h.height;
  } else {
    RawSensorFromIds(h, &info.width, &info.height);
    if (info.width == 0) {
      // No geometry anywhere: the documented defaults of each encoding.
      const bool evt3 = enc == RawEncoding::kEvt3;
      info.width = evt3 ? 1280 : 640;
      info.height = evt3 ? 720 : 480;
      info.warnings.push_back("header gives no geometry: assuming " + std::to_string(info.width) + "x" +
                              std::to_string(info.height) + " (use --size to override)");
    }
  }
  return Status::Ok();
}

namespace {

class RawReader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    auto file = MapInput(path);
    if (!file.ok()) return file.status();
    std::unique_ptr<RawReader> r(new RawReader());
    r->file_ = *file;
    r->opts_ = opts;
    const RawHeader h = ParseRawHeader(r->file_->data(), r->file_->size());
    r->header_ = h;
    SACCADE_RETURN_IF_ERROR(RawInfoFromHeader(h, opts, path, &r->encoding_, &r->info_));
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const auto gen = header_.keys.find("generator");
    const bool ours = gen != header_.keys.end() && gen->second == "saccade";
    auto dec = MakeRawDecoder(encoding_, info_.width, info_.height, ours);
    EventBatch batch(&sink);
    const uint8_t* data = file_->data();
    const size_t begin = header_.data_offset, end = file_->size();
    file_->advise_sequential(begin, end - begin);
    constexpr size_t kChunk = 8 << 20;
    const size_t wb = dec->word_bytes();
    Status damage;
    size_t pos = begin;
    while (pos + wb <= end) {
      const size_t n = std::min(kChunk, (end - pos) / wb * wb);
      damage = dec->decode(data + pos, n, pos, batch);
      if (!damage.ok()) break;
      file_->release(pos, n);
      pos += n;
      if (!progress.report(static_cast<double>(pos - begin) / std::max<size_t>(1, end - begin), "decoding"))
        return CancelledReading(info_.path);
    }
    if (damage.ok() && pos < end) {
      damage = Status::BadInput("byte " + std::to_string(pos) + ": file ends inside a " + std::to_string(wb) +
                                "-byte word (" + std::to_string(end - pos) + " trailing bytes): truncated?");
    }
    if (!damage.ok()) {
      if (damage.code() != StatusCode::kBadInput) return damage;
      SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    }
    SACCADE_RETURN_IF_ERROR(batch.flush());
    if (!dec->triggers.empty()) {
      // Triggers come in stream order; keep them time-sorted for consumers.
      std::stable_sort(dec->triggers.begin(), dec->triggers.end(),
                       [](const Trigger& a, const Trigger& b) { return a.t_us < b.t_us; });
      SACCADE_RETURN_IF_ERROR(sink.on_triggers(dec->triggers.data(), dec->triggers.size()));
    }
    return Status::Ok();
  }

 private:
  RawReader() = default;
  std::shared_ptr<const MappedFile> file_;
  ReadOptions opts_;
  RawHeader header_;
  RawEncoding encoding_ = RawEncoding::kUnknown;
};

}  // namespace

ReaderFormat RawReaderFormat() {
  ReaderFormat f;
  f.name = "raw";
  f.description = "Prophesee RAW (EVT 2.0, EVT 2.1, EVT 3.0)";
  f.extensions = {".raw"};
  f.sniff = [](const std::string& head) {
    const RawHeader h = ParseRawHeader(reinterpret_cast<const uint8_t*>(head.data()), head.size());
    return h.encoding != RawEncoding::kUnknown;
  };
  f.create = RawReader::Create;
  return f;
}

}  // namespace saccade::io
