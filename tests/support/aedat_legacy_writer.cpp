#include "tests/support/aedat_legacy_writer.h"

#include <cmath>
#include <cstring>

namespace saccade::test {

namespace {

void PutBig32(std::string* s, uint32_t v) {
  for (int k = 3; k >= 0; --k) s->push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}

template <class T>
void PutLittle(std::string* s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s->append(b, sizeof(T));
}

const char kJaerHeader[] =
    "#!AER-DAT2.0\r\n# This is a raw AE data file - do not edit\r\n"
    "# Data format is int32 address, int32 timestamp (8 bytes total), repeated for each event\r\n"
    "# Timestamps tick is 1 us\r\n";

void PutPacketHeader(std::string* s, int16_t type, int16_t source, int32_t size, int32_t overflow, int32_t n) {
  PutLittle<int16_t>(s, type);
  PutLittle<int16_t>(s, source);
  PutLittle<int32_t>(s, size);
  PutLittle<int32_t>(s, 4);  // timestamp offset
  PutLittle<int32_t>(s, overflow);
  PutLittle<int32_t>(s, n);  // capacity
  PutLittle<int32_t>(s, n);  // number
  PutLittle<int32_t>(s, n);  // valid
}

}  // namespace

std::string BuildAedat2Davis(const Aedat2DavisContent& c) {
  std::string s = kJaerHeader;
  if (!c.chip.empty()) s += "# AEChip: " + c.chip + "\r\n";
  size_t ext = 0;
  for (const Event& e : c.events) {
    while (ext < c.external_us.size() && c.external_us[ext] <= e.t_us) {
      PutBig32(&s, 1u << 10);
      PutBig32(&s, static_cast<uint32_t>(c.external_us[ext++]));
    }
    const uint32_t y = static_cast<uint32_t>(c.height - 1 - e.y);
    PutBig32(&s, (y << 22) | (uint32_t{e.x} << 12) | (uint32_t(e.polarity & 1) << 11));
    PutBig32(&s, static_cast<uint32_t>(e.t_us));
    for (int k = 0; k < c.aps_samples_per_event; ++k) {
      PutBig32(&s, 0x80000000u | (uint32_t(k & 1) << 10) | 0x155u);  // reset / signal read, ADC 0x155
      PutBig32(&s, static_cast<uint32_t>(e.t_us + 3));               // APS clocks need not be ordered
    }
    for (int k = 0; k < c.imu_words_per_event; ++k) {
      PutBig32(&s, 0x80000C00u | (uint32_t(k % 7) << 28) | (0x1234u << 12));
      PutBig32(&s, static_cast<uint32_t>(e.t_us));
    }
  }
  while (ext < c.external_us.size()) {
    PutBig32(&s, 1u << 10);
    PutBig32(&s, static_cast<uint32_t>(c.external_us[ext++]));
  }
  return s;
}

std::string BuildAedat2Dvs128(const std::vector<Event>& events) {
  std::string s = kJaerHeader;
  for (const Event& e : events) {
    const uint32_t rx = 127u - e.x, ry = 127u - e.y;
    PutBig32(&s, (ry << 8) | (rx << 1) | uint32_t(e.polarity & 1));
    PutBig32(&s, static_cast<uint32_t>(e.t_us));
  }
  return s;
}

std::string BuildAedat31(const Aedat3Content& c) {
  std::string s = "#!AER-DAT3.1\r\n#Format: RAW\r\n#Source 1: " + c.source +
                  "\r\n#Start-Time: 2017-01-21 11:48:55 (TZ+0100)\r\n#!END-HEADER\r\n";
  const auto overflow_of = [](int64_t t) { return static_cast<int32_t>(t >> 31); };
  const auto low_of = [](int64_t t) { return static_cast<int32_t>(t & 0x7FFFFFFF); };
  for (const auto& pk : c.polarity_packets) {
    // One packet per overflow epoch, as libcaer starts a new packet on a wrap.
    size_t i = 0;
    while (i < pk.size()) {
      size_t j = i;
      while (j < pk.size() && overflow_of(pk[j].t_us) == overflow_of(pk[i].t_us)) ++j;
      const int32_t n = static_cast<int32_t>(j - i) + c.invalid_per_packet;
      PutPacketHeader(&s, 1, 1, 8, overflow_of(pk[i].t_us), n);
      for (size_t k = i; k < j; ++k) {
        const Event& e = pk[k];
        PutLittle<uint32_t>(&s, (uint32_t{e.x} << 17) | (uint32_t{e.y} << 2) | (uint32_t(e.polarity & 1) << 1) | 1u);
        PutLittle<int32_t>(&s, low_of(e.t_us));
      }
      for (int k = 0; k < c.invalid_per_packet; ++k) {
        PutLittle<uint32_t>(&s, (5u << 17) | (5u << 2));  // valid bit clear
        PutLittle<int32_t>(&s, low_of(pk[j - 1].t_us));
      }
      i = j;
    }
  }
  if (!c.triggers.empty()) {
    PutPacketHeader(&s, 0, 1, 8, overflow_of(c.triggers[0].t_us), static_cast<int32_t>(c.triggers.size()));
    for (const io::Trigger& t : c.triggers) {
      PutLittle<uint32_t>(&s, ((t.value ? 2u : 3u) << 1) | 1u);
      PutLittle<int32_t>(&s, low_of(t.t_us));
    }
  }
  for (const auto& pk : c.imu_packets) {
    if (pk.empty()) continue;
    PutPacketHeader(&s, 3, 1, 36, overflow_of(pk[0].t_us), static_cast<int32_t>(pk.size()));
    for (const io::ImuSample& m : pk) {
      PutLittle<uint32_t>(&s, 1u);
      PutLittle<int32_t>(&s, low_of(m.t_us));
      for (int k = 0; k < 3; ++k) PutLittle<float>(&s, static_cast<float>(m.accel_m_s2[k] / 9.80665));
      for (int k = 0; k < 3; ++k) PutLittle<float>(&s, static_cast<float>(m.gyro_rad_s[k] * 180.0 / M_PI));
      PutLittle<float>(&s, m.temperature_c);
    }
  }
  for (int f = 0; f < c.frame_packets; ++f) {
    // libcaer's frame event: info, four timestamps, lengths, positions, then pixels.
    const int32_t size = 36 + 2 * 2 * 2;
    PutLittle<int16_t>(&s, 2);
    PutLittle<int16_t>(&s, 1);
    PutLittle<int32_t>(&s, size);
    PutLittle<int32_t>(&s, 12);  // the frame's exposure-start timestamp
    PutLittle<int32_t>(&s, 0);
    PutLittle<int32_t>(&s, 1);
    PutLittle<int32_t>(&s, 1);
    PutLittle<int32_t>(&s, 1);
    PutLittle<uint32_t>(&s, 1u);
    for (int k = 0; k < 4; ++k) PutLittle<int32_t>(&s, 1000 * f + k);
    for (int32_t v : {2, 2, 0, 0}) PutLittle<int32_t>(&s, v);
    for (int k = 0; k < 4; ++k) PutLittle<uint16_t>(&s, static_cast<uint16_t>(1000 * k));
  }
  return s;
}

}  // namespace saccade::test
