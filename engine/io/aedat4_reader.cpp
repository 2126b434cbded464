// iniVation AEDAT 4.0: magic, size-prefixed IOHeader flatbuffer (compression,
// data table position, DV XML stream description), then packets
// {int32 stream id, int32 size, compressed size-prefixed flatbuffer}. Every
// flatbuffer is checked by the flatbuffers verifier before it is read.
#include <cstring>
#include <map>

#include "engine/io/aedat4_format.h"
#include "engine/io/aedat4_packets.h"
#include "engine/io/reader.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

class Aedat4Reader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    auto file = MapInput(path);
    if (!file.ok()) return file.status();
    std::unique_ptr<Aedat4Reader> r(new Aedat4Reader());
    r->file_ = *file;
    r->opts_ = opts;
    SACCADE_RETURN_IF_ERROR(r->read_header(path));
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const uint8_t* d = file_->data();
    Status damage;
    const std::vector<Aedat4Packet> list = ListAedat4Packets(d, file_->size(), header_, &damage);
    const Status list_damage = damage;
    damage = Status::Ok();
    EventBatch batch(&sink);
    Aedat4PacketDecoder packets(&header_, event_stream_, info_.width, info_.height);
    for (size_t k = 0; k < list.size(); ++k) {
      const Aedat4Packet& pk = list[k];
      damage = packets.decode(pk.stream_id, d + pk.body_offset, pk.body_bytes, pk.header_offset, batch);
      if (!damage.ok()) break;
      if (!progress.report(static_cast<double>(k + 1) / list.size(), "decoding")) return CancelledReading(info_.path);
    }
    if (damage.ok()) damage = list_damage;
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    SACCADE_RETURN_IF_ERROR(batch.flush());
    auto& triggers = packets.triggers;
    auto& imu = packets.imu;
    std::stable_sort(triggers.begin(), triggers.end(), [](const Trigger& a, const Trigger& b) { return a.t_us < b.t_us; });
    std::stable_sort(imu.begin(), imu.end(), [](const ImuSample& a, const ImuSample& b) { return a.t_us < b.t_us; });
    SACCADE_RETURN_IF_ERROR(sink.on_triggers(triggers.data(), triggers.size()));
    SACCADE_RETURN_IF_ERROR(sink.on_imu(imu.data(), imu.size()));
    if (packets.frames) info_.metadata["frames"] = std::to_string(packets.frames);
    std::string pk;
    for (const auto& [id, n] : packets.packets) pk += (pk.empty() ? "" : ", ") + std::to_string(id) + ":" + std::to_string(n);
    info_.metadata["aedat4_packets"] = pk;
    return Status::Ok();
  }

 private:
  Aedat4Reader() = default;

  Status read_header(const std::string& path) {
    info_.path = path;
    info_.format = "aedat4";
    auto h = ParseAedat4Header(file_->data(), file_->size());
    if (!h.ok()) return h.status().WithContext(path);
    header_ = std::move(h).value();
    const int compression_ = header_.compression;
    const auto& streams_ = header_.streams;
    static const char* kCompression[] = {"none", "lz4", "lz4-high", "zstd", "zstd-high"};
    info_.metadata["compression"] = kCompression[compression_];
    std::string list;
    for (const auto& s : streams_) {
      list += (list.empty() ? "" : ", ") + std::to_string(s.id) + ":" + s.type + "(" + s.name + ")";
      if (s.type == "EVTS" && event_stream_ < 0) {
        event_stream_ = s.id;
        info_.width = opts_.width > 0 ? opts_.width : s.size_x;
        info_.height = opts_.height > 0 ? opts_.height : s.size_y;
        if (!s.source.empty()) info_.metadata["source"] = s.source;
        info_.metadata["ts_offset_us"] = std::to_string(s.ts_offset);
      } else if (s.type == "EVTS") {
        info_.warnings.push_back("only the first event stream is read; stream " + std::to_string(s.id) + " is skipped");
      }
    }
    info_.metadata["aedat4_streams"] = list;
    return Status::Ok();
  }

  std::shared_ptr<const MappedFile> file_;
  ReadOptions opts_;
  Aedat4Header header_;
  int event_stream_ = -1;
};

}  // namespace

ReaderFormat Aedat4ReaderFormat() {
  ReaderFormat f;
  f.name = "aedat4";
  f.description = "iniVation AEDAT 4.0 (events, IMU, triggers; LZ4 / zstd)";
  f.extensions = {".aedat4"};
  f.sniff = [](const std::string& head) {
    return head.size() >= kAedat4MagicBytes && std::memcmp(head.data(), kAedat4Magic, kAedat4MagicBytes) == 0;
  };
  f.create = Aedat4Reader::Create;
  return f;
}

}  // namespace saccade::io
