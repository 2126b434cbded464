// AEDAT 4.0 container pieces shared by the reader and the test writer: the
// magic, the DV XML stream description, packet decompression.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::io {

inline constexpr char kAedat4Magic[] = "#!AER-DAT4.0\r\n";  // 14 bytes without the NUL
inline constexpr size_t kAedat4MagicBytes = 14;

struct Aedat4Stream {
  int id = -1;
  std::string type;         // "EVTS", "FRME", "IMUS", "TRIG"
  std::string name;         // originalOutputName ("events", "imu", ...)
  std::string compression;  // as the XML says
  int size_x = 0, size_y = 0;
  std::string source;       // camera, e.g. "DVXplorer_DXB00010"
  int64_t ts_offset = 0;
};

// Parses the IOHeader's infoNode (DV XML). Fails with what is missing.
Result<std::vector<Aedat4Stream>> ParseAedat4Streams(const std::string& xml);

struct Aedat4Header {
  int compression = 0;       // 0 none, 1 LZ4, 2 LZ4 high, 3 zstd, 4 zstd high
  int64_t table_pos = -1;    // byte offset of the FileDataTable, -1 if absent
  size_t packets_begin = 0;  // first packet header
  std::vector<Aedat4Stream> streams;
  const Aedat4Stream* stream(int id) const;
};

// Magic, IOHeader flatbuffer (verified), stream description. Errors name the byte.
Result<Aedat4Header> ParseAedat4Header(const uint8_t* data, size_t size);

// One packet: its stream and where its compressed body lies.
struct Aedat4Packet {
  int stream_id = -1;
  size_t header_offset = 0;  // the 8-byte packet header
  size_t body_offset = 0;
  size_t body_bytes = 0;
};

// The packets in file order up to the FileDataTable (or the end). A packet header
// cut short or claiming more bytes than remain ends the list with that damage
// in *damage (Ok otherwise).
std::vector<Aedat4Packet> ListAedat4Packets(const uint8_t* data, size_t size, const Aedat4Header& h, Status* damage);

// Decompresses one packet body (compression as in IOHeader: 0 none, 1/2 LZ4 frame,
// 3/4 zstd frame). Output is appended to *out (cleared first).
Status DecompressAedat4Packet(int compression, const uint8_t* data, size_t size, std::vector<uint8_t>* out);

}  // namespace saccade::io
