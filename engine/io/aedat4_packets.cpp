#include "engine/io/aedat4_packets.h"

#include <cmath>

#include "engine/io/aedat4/events_generated.h"
#include "engine/io/aedat4/frame_generated.h"
#include "engine/io/aedat4/imus_generated.h"
#include "engine/io/aedat4/triggers_generated.h"

namespace saccade::io {

namespace {

constexpr double kGravity = 9.80665;  // m/s^2 per g
constexpr double kDegToRad = M_PI / 180.0;

template <class T>
const T* VerifiedRoot(const std::vector<uint8_t>& buf, const char* identifier) {
  flatbuffers::Verifier v(buf.data(), buf.size());
  if (!v.VerifySizePrefixedBuffer<T>(identifier)) return nullptr;
  return flatbuffers::GetSizePrefixedRoot<T>(buf.data());
}

}  // namespace

Status Aedat4PacketDecoder::decode(int stream_id, const uint8_t* body, size_t n, uint64_t header_offset,
                                   EventBatch& batch) {
  const Aedat4Stream* s = header_->stream(stream_id);
  if (!s) return Status::Ok();  // a stream the description does not list: skip it
  ++packets[stream_id];
  const auto bad = [&](const std::string& why) {
    return Status::BadInput("byte " + std::to_string(header_offset) + ": " + s->type + " packet of stream " +
                            std::to_string(stream_id) + ": " + why);
  };
  Status dz = DecompressAedat4Packet(header_->compression, body, n, &buf_);
  if (!dz.ok()) return bad(dz.message());
  if (s->type == "EVTS" && stream_id == event_stream_) {
    const auto* pkt = VerifiedRoot<aedat4::EventPacket>(buf_, "EVTS");
    if (!pkt) return bad("not a valid EventPacket flatbuffer");
    if (!pkt->elements()) return Status::Ok();
    const uint32_t w = width_ > 0 ? width_ : 0xFFFFFFFFu, h = height_ > 0 ? height_ : 0xFFFFFFFFu;
    for (const aedat4::Event* e : *pkt->elements()) {
      const int64_t t = e->timestamp();
      const int x = e->x(), y = e->y();
      if (t < last_t_)
        return bad("event at t=" + std::to_string(t) + " us is older than the previous one at t=" +
                   std::to_string(last_t_) + " us");
      if (x < 0 || y < 0 || static_cast<uint32_t>(x) >= w || static_cast<uint32_t>(y) >= h)
        return bad("event at (" + std::to_string(x) + ", " + std::to_string(y) + ") lies outside the " +
                   std::to_string(width_) + "x" + std::to_string(height_) + " sensor");
      last_t_ = t;
      if (batch.room() == 0) SACCADE_RETURN_IF_ERROR(batch.flush());
      batch.push(Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), e->polarity() ? 1 : 0));
    }
  } else if (s->type == "IMUS") {
    const auto* pkt = VerifiedRoot<aedat4::IMUPacket>(buf_, "IMUS");
    if (!pkt) return bad("not a valid IMUPacket flatbuffer");
    if (!pkt->elements()) return Status::Ok();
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
    const auto* pkt = VerifiedRoot<aedat4::TriggerPacket>(buf_, "TRIG");
    if (!pkt) return bad("not a valid TriggerPacket flatbuffer");
    if (!pkt->elements()) return Status::Ok();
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
    if (!VerifiedRoot<aedat4::Frame>(buf_, "FRME")) return bad("not a valid Frame flatbuffer");
    ++frames;
  }
  return Status::Ok();
}

}  // namespace saccade::io
