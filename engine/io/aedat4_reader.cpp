// iniVation AEDAT 4.0: magic, size-prefixed IOHeader flatbuffer (compression,
// data table position, DV XML stream description), then packets
// {int32 stream id, int32 size, compressed size-prefixed flatbuffer}. Every
// flatbuffer is checked by the flatbuffers verifier before it is read.
#include <cmath>
#include <cstring>
#include <map>

#include "engine/io/aedat4/events_generated.h"
#include "engine/io/aedat4/frame_generated.h"
#include "engine/io/aedat4/imus_generated.h"
#include "engine/io/aedat4/triggers_generated.h"
#include "engine/io/aedat4_format.h"
#include "engine/io/reader.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

constexpr double kGravity = 9.80665;        // m/s^2 per g
constexpr double kDegToRad = M_PI / 180.0;

template <class T>
const T* VerifiedRoot(const std::vector<uint8_t>& buf, const char* identifier) {
  flatbuffers::Verifier v(buf.data(), buf.size());
  if (!v.VerifySizePrefixedBuffer<T>(identifier)) return nullptr;
  return flatbuffers::GetSizePrefixedRoot<T>(buf.data());
}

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
    std::vector<uint8_t> buf;
    std::vector<Trigger> triggers;
    std::vector<ImuSample> imu;
    int64_t last_t = INT64_MIN;
    uint64_t frames = 0;
    std::map<int, uint64_t> packets;  // per stream id
    const uint32_t w = info_.width > 0 ? info_.width : 0xFFFFFFFFu, h = info_.height > 0 ? info_.height : 0xFFFFFFFFu;
    for (size_t k = 0; k < list.size(); ++k) {
      const Aedat4Packet& pk = list[k];
      const int stream_id = pk.stream_id;
      const size_t body = pk.body_offset;
      const Aedat4Stream* s = header_.stream(stream_id);
      if (!s) continue;  // a stream the description does not list: skip it
      ++packets[stream_id];
      Status dz = DecompressAedat4Packet(header_.compression, d + body, pk.body_bytes, &buf);
      const auto bad = [&](const std::string& why) {
        return Status::BadInput("byte " + std::to_string(body - 8) + ": " + s->type + " packet of stream " +
                                std::to_string(stream_id) + ": " + why);
      };
      if (!dz.ok()) {
        damage = bad(dz.message());
        break;
      }
      if (s->type == "EVTS" && stream_id == event_stream_) {
        const auto* pkt = VerifiedRoot<aedat4::EventPacket>(buf, "EVTS");
        if (!pkt) {
          damage = bad("not a valid EventPacket flatbuffer");
          break;
        }
        if (!pkt->elements()) continue;
        for (const aedat4::Event* e : *pkt->elements()) {
          const int64_t t = e->timestamp();
          const int x = e->x(), y = e->y();
          if (t < last_t) {
            damage = bad("event at t=" + std::to_string(t) + " us is older than the previous one at t=" +
                         std::to_string(last_t) + " us");
            break;
          }
          if (x < 0 || y < 0 || static_cast<uint32_t>(x) >= w || static_cast<uint32_t>(y) >= h) {
            damage = bad("event at (" + std::to_string(x) + ", " + std::to_string(y) + ") lies outside the " +
                         std::to_string(info_.width) + "x" + std::to_string(info_.height) + " sensor");
            break;
          }
          last_t = t;
          if (batch.room() == 0) SACCADE_RETURN_IF_ERROR(batch.flush());
          batch.push(Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), e->polarity() ? 1 : 0));
        }
        if (!damage.ok()) break;
      } else if (s->type == "IMUS") {
        const auto* pkt = VerifiedRoot<aedat4::IMUPacket>(buf, "IMUS");
        if (!pkt) {
          damage = bad("not a valid IMUPacket flatbuffer");
          break;
        }
        if (!pkt->elements()) continue;
        for (const aedat4::IMU* m : *pkt->elements()) {
          ImuSample x;
          x.t_us = m->timestamp();
          x.accel_m_s2[0] = static_cast<float>(m->accelerometer_x() * kGravity);
          x.accel_m_s2[1] = static_cast<float>(m->accelerometer_y() * kGravity);
          x.accel_m_s2[2] = static_cast<float>(m->accelerometer_z() * kGravity);
          x.gyro_rad_s[0] = static_cast<float>(m->gyroscope_x() * kDegToRad);
          x.gyro_rad_s[1] = static_cast<float>(m->gyroscope_y() * kDegToRad);
          x.gyro_rad_s[2] = static_cast<float>(m->gyroscope_z() * kDegToRad);
          x.temperature_c = m->temperature();
          imu.push_back(x);
        }
      } else if (s->type == "TRIG") {
        const auto* pkt = VerifiedRoot<aedat4::TriggerPacket>(buf, "TRIG");
        if (!pkt) {
          damage = bad("not a valid TriggerPacket flatbuffer");
          break;
        }
        if (!pkt->elements()) continue;
        for (const aedat4::Trigger* tr : *pkt->elements()) {
          Trigger x;
          x.t_us = tr->timestamp();
          x.id = static_cast<uint8_t>(tr->type());
          const auto type = tr->type();
          x.value = type == aedat4::TriggerType_EXTERNAL_SIGNAL_FALLING_EDGE ||
                            type == aedat4::TriggerType_EXTERNAL_GENERATOR_FALLING_EDGE
                        ? 0
                        : 1;
          triggers.push_back(x);
        }
      } else if (s->type == "FRME") {
        if (!VerifiedRoot<aedat4::Frame>(buf, "FRME")) {
          damage = bad("not a valid Frame flatbuffer");
          break;
        }
        ++frames;
      }
      if (!progress.report(static_cast<double>(k + 1) / list.size(), "decoding")) return CancelledReading(info_.path);
    }
    if (damage.ok()) damage = list_damage;
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    SACCADE_RETURN_IF_ERROR(batch.flush());
    std::stable_sort(triggers.begin(), triggers.end(), [](const Trigger& a, const Trigger& b) { return a.t_us < b.t_us; });
    std::stable_sort(imu.begin(), imu.end(), [](const ImuSample& a, const ImuSample& b) { return a.t_us < b.t_us; });
    SACCADE_RETURN_IF_ERROR(sink.on_triggers(triggers.data(), triggers.size()));
    SACCADE_RETURN_IF_ERROR(sink.on_imu(imu.data(), imu.size()));
    if (frames) info_.metadata["frames"] = std::to_string(frames);
    std::string pk;
    for (const auto& [id, n] : packets) pk += (pk.empty() ? "" : ", ") + std::to_string(id) + ":" + std::to_string(n);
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
