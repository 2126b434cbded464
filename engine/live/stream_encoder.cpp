#include "engine/live/stream_encoder.h"

#include <lz4frame.h>

#include <cmath>
#include <cstring>

#include "engine/io/aedat4/events_generated.h"
#include "engine/io/aedat4/imus_generated.h"
#include "engine/io/aedat4/ioheader_generated.h"
#include "engine/io/aedat4/triggers_generated.h"

namespace saccade::live {

namespace {

class Aedat4Encoder final : public StreamEncoder {
 public:
  Aedat4Encoder(const io::WriteInput& about, bool lz4) : lz4_(lz4) {
    auto src = about.metadata.find("source");
    source_ = src != about.metadata.end() ? src->second : "Saccade";
    width_ = about.width;
    height_ = about.height;
  }

  std::string header() const override {
    flatbuffers::FlatBufferBuilder fb;
    const auto info = fb.CreateString(Xml());
    const auto h = aedat4::CreateIOHeader(fb, lz4_ ? aedat4::CompressionType_LZ4 : aedat4::CompressionType_NONE, -1, info);
    fb.FinishSizePrefixed(h, "IOHE");
    return std::string(reinterpret_cast<const char*>(fb.GetBufferPointer()), fb.GetSize());
  }

  Status encode(const io::WriteInput& in, std::string* out) override {
    if (!in.events.empty()) {
      flatbuffers::FlatBufferBuilder fb(in.events.size() * sizeof(aedat4::Event) + 64);
      aedat4::Event* ev = nullptr;
      const auto vec = fb.CreateUninitializedVectorOfStructs(in.events.size(), &ev);
      for (const Event& e : in.events)
        *ev++ = aedat4::Event(e.t_us, static_cast<int16_t>(e.x), static_cast<int16_t>(e.y), e.polarity != 0);
      fb.FinishSizePrefixed(aedat4::CreateEventPacket(fb, vec), "EVTS");
      packet(0, fb, out);
    }
    if (!in.triggers.empty()) {
      flatbuffers::FlatBufferBuilder fb;
      std::vector<flatbuffers::Offset<aedat4::Trigger>> v;
      for (const io::Trigger& t : in.triggers) {
        // A trigger read from AEDAT 4.0 keeps its type as its id; others are
        // external signal edges.
        const int type = t.id <= static_cast<int>(aedat4::TriggerType_MAX) && t.id != 0
                             ? t.id
                             : (t.value ? static_cast<int>(aedat4::TriggerType_EXTERNAL_SIGNAL_RISING_EDGE)
                                        : static_cast<int>(aedat4::TriggerType_EXTERNAL_SIGNAL_FALLING_EDGE));
        v.push_back(aedat4::CreateTrigger(fb, t.t_us, static_cast<aedat4::TriggerType>(type)));
      }
      const auto vec = fb.CreateVector(v);
      fb.FinishSizePrefixed(aedat4::CreateTriggerPacket(fb, vec), "TRIG");
      packet(1, fb, out);
    }
    if (!in.imu.empty()) {
      flatbuffers::FlatBufferBuilder fb;
      std::vector<flatbuffers::Offset<aedat4::IMU>> v;
      const double g = 9.80665, d = 180.0 / M_PI;  // DV's units: g and degrees per second
      for (const io::ImuSample& s : in.imu)
        v.push_back(aedat4::CreateIMU(fb, s.t_us, s.temperature_c, static_cast<float>(s.accel_m_s2[0] / g),
                                      static_cast<float>(s.accel_m_s2[1] / g), static_cast<float>(s.accel_m_s2[2] / g),
                                      static_cast<float>(s.gyro_rad_s[0] * d), static_cast<float>(s.gyro_rad_s[1] * d),
                                      static_cast<float>(s.gyro_rad_s[2] * d), 0, 0, 0));
      const auto vec = fb.CreateVector(v);
      fb.FinishSizePrefixed(aedat4::CreateIMUPacket(fb, vec), "IMUS");
      packet(2, fb, out);
    }
    return Status::Ok();
  }

 private:
  void packet(int32_t stream, flatbuffers::FlatBufferBuilder& fb, std::string* out) const {
    const uint8_t* d = fb.GetBufferPointer();
    const size_t n = fb.GetSize();
    const size_t at = out->size();
    out->append(reinterpret_cast<const char*>(&stream), 4);
    out->append(4, '\0');  // the size, below
    size_t body = n;
    if (lz4_) {
      out->resize(at + 8 + LZ4F_compressFrameBound(n, nullptr));
      body = LZ4F_compressFrame(&(*out)[at + 8], out->size() - at - 8, d, n, nullptr);
      out->resize(at + 8 + body);
    } else {
      out->append(reinterpret_cast<const char*>(d), n);
    }
    const int32_t size = static_cast<int32_t>(body);
    std::memcpy(&(*out)[at + 4], &size, 4);
  }

  std::string Xml() const {
    const std::string comp = lz4_ ? "LZ4" : "NONE";
    std::string x = "<dv version=\"2.0\"><node name=\"outInfo\" path=\"/outInfo/\">";
    const auto node = [&](int id, const char* type, const char* name, bool geometry) {
      const std::string path = "/outInfo/" + std::to_string(id) + "/";
      x += "<node name=\"" + std::to_string(id) + "\" path=\"" + path + "\">";
      x += "<attr key=\"compression\" type=\"string\">" + comp + "</attr>";
      x += "<attr key=\"originalOutputName\" type=\"string\">" + std::string(name) + "</attr>";
      x += "<attr key=\"typeIdentifier\" type=\"string\">" + std::string(type) + "</attr>";
      x += "<node name=\"info\" path=\"" + path + "info/\">";
      if (geometry) {
        x += "<attr key=\"sizeX\" type=\"int\">" + std::to_string(width_) + "</attr>";
        x += "<attr key=\"sizeY\" type=\"int\">" + std::to_string(height_) + "</attr>";
      }
      x += "<attr key=\"source\" type=\"string\">" + Escape(source_) + "</attr></node></node>";
    };
    node(0, "EVTS", "events", true);
    node(1, "TRIG", "triggers", false);
    node(2, "IMUS", "imu", false);
    x += "</node></dv>";
    return x;
  }
  static std::string Escape(const std::string& s) {
    std::string o;
    for (char c : s) {
      if (c == '<') o += "&lt;";
      else if (c == '>') o += "&gt;";
      else if (c == '&') o += "&amp;";
      else if (c == '"') o += "&quot;";
      else o += c;
    }
    return o;
  }

  bool lz4_;
  std::string source_;
  int width_ = 0, height_ = 0;
};

class RawEncoder final : public StreamEncoder {
 public:
  RawEncoder(const io::WriteInput& about, std::string encoding)
      : about_(about), encoding_(encoding), words_(std::move(encoding)) {}
  std::string header() const override { return io::RawStreamHeader(about_, encoding_); }
  Status encode(const io::WriteInput& slice, std::string* out) override { return words_.encode(slice, out); }

 private:
  io::WriteInput about_;
  std::string encoding_;
  io::RawWordEncoder words_;
};

}  // namespace

Result<std::unique_ptr<StreamEncoder>> MakeStreamEncoder(const std::string& format, const io::WriteInput& about,
                                                         int64_t t_last_us, const std::string& compression) {
  if (compression != "none" && compression != "lz4")
    return Status::InvalidArgument("stream compression '" + compression + "': none or lz4");
  if (format == "aedat4") {
    if (about.width > 32767 || about.height > 32767)
      return Status::InvalidArgument("AEDAT 4.0 holds coordinates up to 32767");
    return std::unique_ptr<StreamEncoder>(new Aedat4Encoder(about, compression == "lz4"));
  }
  if (format == "evt2" || format == "evt3") {
    // EVT 2.0's clock: 28 bits of 64 us; EVT 3.0's: 24 + 12 bits of 1 us.
    const int64_t limit = format == "evt2" ? (int64_t{1} << 34) : (int64_t{1} << 36);
    if (t_last_us >= limit)
      return Status::InvalidArgument(format + " cannot carry timestamps from " + std::to_string(limit) +
                                     " us on (the recording reaches t=" + std::to_string(t_last_us) +
                                     " us, e.g. a Unix-time clock): use --format aedat4");
    if (about.width > 2048 || about.height > 2048)
      return Status::InvalidArgument(format + " holds coordinates up to 2047; the sensor is " +
                                     std::to_string(about.width) + "x" + std::to_string(about.height));
    return std::unique_ptr<StreamEncoder>(new RawEncoder(about, format));
  }
  return Status::InvalidArgument("stream format '" + format + "': aedat4, evt2 or evt3");
}

}  // namespace saccade::live
