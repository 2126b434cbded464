#include "tests/support/aedat4_writer.h"

#include <lz4frame.h>
#include <zstd.h>

#include <cstring>

#include "engine/io/aedat4/events_generated.h"
#include "engine/io/aedat4/frame_generated.h"
#include "engine/io/aedat4/imus_generated.h"
#include "engine/io/aedat4/ioheader_generated.h"

namespace saccade::test {

namespace {

std::string Compress(int compression, const uint8_t* d, size_t n) {
  if (compression == 1) {
    std::string out(LZ4F_compressFrameBound(n, nullptr), '\0');
    const size_t k = LZ4F_compressFrame(&out[0], out.size(), d, n, nullptr);
    out.resize(k);
    return out;
  }
  if (compression == 3) {
    std::string out(ZSTD_compressBound(n), '\0');
    const size_t k = ZSTD_compress(&out[0], out.size(), d, n, 3);
    out.resize(k);
    return out;
  }
  return std::string(reinterpret_cast<const char*>(d), n);
}

void Packet(std::string* file, int stream, int compression, flatbuffers::FlatBufferBuilder& fb) {
  const std::string body = Compress(compression, fb.GetBufferPointer(), fb.GetSize());
  const int32_t id = stream, size = static_cast<int32_t>(body.size());
  file->append(reinterpret_cast<const char*>(&id), 4);
  file->append(reinterpret_cast<const char*>(&size), 4);
  file->append(body);
}

std::string Xml(const Aedat4Content& c) {
  const char* names[] = {"LZ4", "LZ4", "LZ4_HIGH", "ZSTD"};
  const std::string comp = c.compression == 0 ? "NONE" : names[c.compression];
  std::string x = "<dv version=\"2.0\"><node name=\"outInfo\" path=\"/mainloop/Recorder/outInfo/\">";
  const auto node = [&](int id, const char* type, const char* name, bool geometry) {
    x += "<node name=\"" + std::to_string(id) + "\" path=\"/mainloop/Recorder/outInfo/" + std::to_string(id) + "/\">";
    x += "<attr key=\"compression\" type=\"string\">" + comp + "</attr>";
    x += "<attr key=\"originalOutputName\" type=\"string\">" + std::string(name) + "</attr>";
    x += "<attr key=\"typeIdentifier\" type=\"string\">" + std::string(type) + "</attr>";
    x += "<node name=\"info\" path=\"/mainloop/Recorder/outInfo/" + std::to_string(id) + "/info/\">";
    if (geometry) {
      x += "<attr key=\"sizeX\" type=\"int\">" + std::to_string(c.width) + "</attr>";
      x += "<attr key=\"sizeY\" type=\"int\">" + std::to_string(c.height) + "</attr>";
    }
    x += "<attr key=\"source\" type=\"string\">DAVIS346_TEST</attr></node></node>";
  };
  node(0, "EVTS", "events", true);
  node(1, "FRME", "frames", true);
  node(2, "IMUS", "imu", false);
  x += "</node></dv>";
  return x;
}

}  // namespace

std::string BuildAedat4(const Aedat4Content& c) {
  std::string file = "#!AER-DAT4.0\r\n";
  {
    flatbuffers::FlatBufferBuilder fb;
    const auto info = fb.CreateString(Xml(c));
    const auto h = saccade::aedat4::CreateIOHeader(fb, static_cast<saccade::aedat4::CompressionType>(c.compression), -1, info);
    fb.FinishSizePrefixed(h, "IOHE");
    file.append(reinterpret_cast<const char*>(fb.GetBufferPointer()), fb.GetSize());
  }
  const size_t n = std::max({c.event_packets.size(), c.imu_packets.size(), c.frames.size()});
  for (size_t k = 0; k < n; ++k) {
    if (k < c.event_packets.size()) {
      flatbuffers::FlatBufferBuilder fb;
      std::vector<saccade::aedat4::Event> ev;
      for (const Event& e : c.event_packets[k])
        ev.emplace_back(e.t_us, static_cast<int16_t>(e.x), static_cast<int16_t>(e.y), e.polarity != 0);
      const auto vec = fb.CreateVectorOfStructs(ev);
      fb.FinishSizePrefixed(saccade::aedat4::CreateEventPacket(fb, vec), "EVTS");
      Packet(&file, 0, c.compression, fb);
    }
    if (k < c.frames.size()) {
      flatbuffers::FlatBufferBuilder fb;
      const cv::Mat& m = c.frames[k].second;
      const auto pixels = fb.CreateVector(m.data, m.total() * m.elemSize());
      const auto fmt = m.channels() == 3 ? saccade::aedat4::FrameFormat_BGR : saccade::aedat4::FrameFormat_GRAY;
      const int64_t t = c.frames[k].first;
      fb.FinishSizePrefixed(saccade::aedat4::CreateFrame(fb, t, t - 500, t + 500, t - 400, t + 400, fmt,
                                                    static_cast<int16_t>(m.cols), static_cast<int16_t>(m.rows), 0, 0,
                                                    pixels),
                            "FRME");
      Packet(&file, 1, c.compression, fb);
    }
    if (k < c.imu_packets.size()) {
      flatbuffers::FlatBufferBuilder fb;
      std::vector<flatbuffers::Offset<saccade::aedat4::IMU>> v;
      for (const auto& s : c.imu_packets[k]) {
        const double g = 9.80665, d = 180.0 / M_PI;
        v.push_back(saccade::aedat4::CreateIMU(fb, s.t_us, s.temperature_c, static_cast<float>(s.accel_m_s2[0] / g),
                                          static_cast<float>(s.accel_m_s2[1] / g), static_cast<float>(s.accel_m_s2[2] / g),
                                          static_cast<float>(s.gyro_rad_s[0] * d), static_cast<float>(s.gyro_rad_s[1] * d),
                                          static_cast<float>(s.gyro_rad_s[2] * d), 0, 0, 0));
      }
      const auto vec = fb.CreateVector(v);
      fb.FinishSizePrefixed(saccade::aedat4::CreateIMUPacket(fb, vec), "IMUS");
      Packet(&file, 2, c.compression, fb);
    }
  }
  return file;
}

}  // namespace saccade::test
