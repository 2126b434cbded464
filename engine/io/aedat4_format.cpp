#include "engine/io/aedat4_format.h"

#include <lz4frame.h>
#include <tinyxml2.h>
#include <zstd.h>

#include <cstring>

#include "engine/io/aedat4/ioheader_generated.h"

namespace saccade::io {

namespace {
const tinyxml2::XMLElement* ChildNode(const tinyxml2::XMLElement* e, const char* name) {
  for (auto* c = e->FirstChildElement("node"); c; c = c->NextSiblingElement("node"))
    if (const char* n = c->Attribute("name"); n && std::strcmp(n, name) == 0) return c;
  return nullptr;
}

const char* AttrValue(const tinyxml2::XMLElement* node, const char* key) {
  if (!node) return nullptr;
  for (auto* a = node->FirstChildElement("attr"); a; a = a->NextSiblingElement("attr"))
    if (const char* k = a->Attribute("key"); k && std::strcmp(k, key) == 0) return a->GetText() ? a->GetText() : "";
  return nullptr;
}
}  // namespace

Result<std::vector<Aedat4Stream>> ParseAedat4Streams(const std::string& xml) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    return Status::BadInput(std::string("stream description XML: ") + doc.ErrorStr());
  const tinyxml2::XMLElement* root = doc.FirstChildElement("dv");
  if (!root) return Status::BadInput("stream description XML has no <dv> element");
  const tinyxml2::XMLElement* out = ChildNode(root, "outInfo");
  if (!out) return Status::BadInput("stream description XML has no outInfo node");
  std::vector<Aedat4Stream> streams;
  for (auto* n = out->FirstChildElement("node"); n; n = n->NextSiblingElement("node")) {
    Aedat4Stream s;
    const char* name = n->Attribute("name");
    if (!name) continue;
    char* end = nullptr;
    s.id = static_cast<int>(std::strtol(name, &end, 10));
    if (end == name) continue;
    if (const char* v = AttrValue(n, "typeIdentifier")) s.type = v;
    if (const char* v = AttrValue(n, "originalOutputName")) s.name = v;
    if (const char* v = AttrValue(n, "compression")) s.compression = v;
    const tinyxml2::XMLElement* info = ChildNode(n, "info");
    if (const char* v = AttrValue(info, "sizeX")) s.size_x = std::atoi(v);
    if (const char* v = AttrValue(info, "sizeY")) s.size_y = std::atoi(v);
    if (const char* v = AttrValue(info, "source")) s.source = v;
    if (const char* v = AttrValue(info, "tsOffset")) s.ts_offset = std::atoll(v);
    streams.push_back(s);
  }
  if (streams.empty()) return Status::BadInput("stream description XML lists no streams under outInfo");
  return streams;
}

const Aedat4Stream* Aedat4Header::stream(int id) const {
  for (const auto& s : streams)
    if (s.id == id) return &s;
  return nullptr;
}

Result<Aedat4Header> ParseAedat4Header(const uint8_t* d, size_t size) {
  if (size < kAedat4MagicBytes || std::memcmp(d, kAedat4Magic, kAedat4MagicBytes) != 0)
    return Status::BadInput("byte 0: not an AEDAT 4.0 file (no '#!AER-DAT4.0' magic)");
  if (size < kAedat4MagicBytes + 4) return Status::BadInput("byte 14: file ends before the IOHeader: truncated");
  uint32_t hlen;
  std::memcpy(&hlen, d + kAedat4MagicBytes, 4);
  if (hlen > size - kAedat4MagicBytes - 4)
    return Status::BadInput("byte 14: IOHeader claims " + std::to_string(hlen) +
                            " bytes, more than the file holds: truncated");
  // Flatbuffers need aligned memory; the header sits at byte 14 of the file.
  const std::vector<uint8_t> buf(d + kAedat4MagicBytes, d + kAedat4MagicBytes + 4 + hlen);
  flatbuffers::Verifier v(buf.data(), buf.size());
  if (!v.VerifySizePrefixedBuffer<aedat4::IOHeader>("IOHE"))
    return Status::BadInput("byte 18: IOHeader is not a valid flatbuffer");
  const auto* ioh = flatbuffers::GetSizePrefixedRoot<aedat4::IOHeader>(buf.data());
  Aedat4Header h;
  h.compression = static_cast<int>(ioh->compression());
  if (h.compression < 0 || h.compression > 4)
    return Status::BadInput("byte 18: unknown compression type " + std::to_string(h.compression));
  h.table_pos = ioh->data_table_position();
  h.packets_begin = kAedat4MagicBytes + 4 + hlen;
  if (!ioh->info_node()) return Status::BadInput("IOHeader has no stream description");
  auto streams = ParseAedat4Streams(ioh->info_node()->str());
  if (!streams.ok()) return streams.status();
  h.streams = std::move(streams).value();
  return h;
}

std::vector<Aedat4Packet> ListAedat4Packets(const uint8_t* d, size_t size, const Aedat4Header& h, Status* damage) {
  *damage = Status::Ok();
  std::vector<Aedat4Packet> out;
  const size_t end = h.table_pos > 0 && static_cast<size_t>(h.table_pos) <= size ? static_cast<size_t>(h.table_pos) : size;
  size_t pos = h.packets_begin;
  while (pos < end) {
    if (end - pos < 8) {
      *damage = Status::BadInput("byte " + std::to_string(pos) + ": packet header cut short (" +
                                 std::to_string(end - pos) + " bytes left): truncated?");
      break;
    }
    int32_t id, bytes;
    std::memcpy(&id, d + pos, 4);
    std::memcpy(&bytes, d + pos + 4, 4);
    if (bytes < 0 || static_cast<size_t>(bytes) > end - pos - 8) {
      *damage = Status::BadInput("byte " + std::to_string(pos) + ": packet of stream " + std::to_string(id) +
                                 " claims " + std::to_string(bytes) + " bytes, more than the " +
                                 std::to_string(end - pos - 8) + " left: truncated or damaged");
      break;
    }
    out.push_back(Aedat4Packet{id, pos, pos + 8, static_cast<size_t>(bytes)});
    pos += 8 + static_cast<size_t>(bytes);
  }
  return out;
}

Status DecompressAedat4Packet(int compression, const uint8_t* data, size_t size, std::vector<uint8_t>* out) {
  out->clear();
  if (compression == 0) {
    out->assign(data, data + size);
    return Status::Ok();
  }
  if (compression == 1 || compression == 2) {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) return Status::Failure("LZ4 context");
    size_t in_pos = 0;
    size_t hint = 1;
    std::vector<uint8_t> chunk(1 << 16);
    while (in_pos < size && hint != 0) {
      size_t in_n = size - in_pos, out_n = chunk.size();
      hint = LZ4F_decompress(ctx, chunk.data(), &out_n, data + in_pos, &in_n, nullptr);
      if (LZ4F_isError(hint)) {
        const std::string why = LZ4F_getErrorName(hint);
        LZ4F_freeDecompressionContext(ctx);
        return Status::BadInput("LZ4 data is corrupt at packet byte " + std::to_string(in_pos) + ": " + why);
      }
      in_pos += in_n;
      out->insert(out->end(), chunk.data(), chunk.data() + out_n);
      if (in_n == 0 && out_n == 0) break;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (hint != 0) return Status::BadInput("LZ4 frame is truncated");
    return Status::Ok();
  }
  if (compression == 3 || compression == 4) {
    ZSTD_DStream* ds = ZSTD_createDStream();
    ZSTD_inBuffer in{data, size, 0};
    std::vector<uint8_t> chunk(ZSTD_DStreamOutSize());
    size_t ret = 1;
    while (in.pos < in.size) {
      ZSTD_outBuffer o{chunk.data(), chunk.size(), 0};
      ret = ZSTD_decompressStream(ds, &o, &in);
      if (ZSTD_isError(ret)) {
        const std::string why = ZSTD_getErrorName(ret);
        ZSTD_freeDStream(ds);
        return Status::BadInput("zstd data is corrupt at packet byte " + std::to_string(in.pos) + ": " + why);
      }
      out->insert(out->end(), chunk.data(), chunk.data() + o.pos);
      if (ret == 0 && in.pos < in.size) continue;  // concatenated frames
      if (o.pos == 0 && ret != 0 && in.pos == in.size) break;
    }
    // Drain what the decoder still holds.
    while (ret != 0) {
      ZSTD_outBuffer o{chunk.data(), chunk.size(), 0};
      ret = ZSTD_decompressStream(ds, &o, &in);
      if (ZSTD_isError(ret) || o.pos == 0) break;
      out->insert(out->end(), chunk.data(), chunk.data() + o.pos);
    }
    ZSTD_freeDStream(ds);
    if (ret != 0) return Status::BadInput("zstd frame is truncated");
    return Status::Ok();
  }
  return Status::Unsupported("AEDAT4 compression type " + std::to_string(compression) + " is not known");
}

}  // namespace saccade::io
