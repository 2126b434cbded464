#include "engine/io/png_writer.h"

#include <isa-l/crc.h>
#include <isa-l/igzip_lib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "engine/core/atomic_file.h"
#include "engine/io/deflate_literals.h"

// The format is the PNG specification's (ISO/IEC 15948, W3C PNG 2nd edition):
// the signature, chunks of {length, type, data, CRC-32 of type and data}, an IHDR,
// the zlib stream of the filtered rows split over IDAT chunks, and an IEND.

namespace saccade::io {

namespace {

constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr size_t kIdatBytes = size_t{1} << 20;  // compressed bytes per IDAT chunk
constexpr size_t kBandBytes = size_t{1} << 18;  // filtered bytes handed to the compressor at a time
constexpr uint8_t kFilterUp = 2;                // each byte less the one above it (zero above the first row)

void PutU32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24), p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8), p[3] = static_cast<uint8_t>(v);
}

// CRC-32 of the PNG specification (reflected, polynomial 0xEDB88320, as zlib's crc32).
uint32_t Crc(uint32_t crc, const uint8_t* p, size_t n) { return crc32_gzip_refl(crc, p, n); }

// Closes the chunk whose n data bytes are at c + 8: its length and type before them, its CRC after.
void FinishChunk(uint8_t* c, const char type[4], size_t n) {
  PutU32(c, static_cast<uint32_t>(n));
  std::memcpy(c + 4, type, 4);
  PutU32(c + 8 + n, Crc(0, c + 4, 4 + n));
}

// A small chunk (IHDR, IEND) written whole.
Status WriteChunk(AtomicFile* f, const char type[4], const uint8_t* data, size_t n) {
  auto space = f->space(12 + n);
  if (!space.ok()) return space.status();
  uint8_t* c = reinterpret_cast<uint8_t*>(*space);
  if (n) std::memcpy(c + 8, data, n);
  FinishChunk(c, type, n);
  return f->commit_space(12 + n);
}

// Row y of `image` in PNG's byte order: RGB(A) for OpenCV's BGR(A), 16-bit samples big-endian.
void PngRow(const cv::Mat& image, int y, uint8_t* out) {
  const uint8_t* in = image.ptr<uint8_t>(y);
  const size_t w = static_cast<size_t>(image.cols);
  switch (image.type()) {
    case CV_8UC3:
      for (size_t i = 0; i < 3 * w; i += 3) out[i] = in[i + 2], out[i + 1] = in[i + 1], out[i + 2] = in[i];
      break;
    case CV_8UC4:
      for (size_t i = 0; i < 4 * w; i += 4)
        out[i] = in[i + 2], out[i + 1] = in[i + 1], out[i + 2] = in[i], out[i + 3] = in[i + 3];
      break;
    case CV_16UC1: {
      const uint16_t* s = image.ptr<uint16_t>(y);
      for (size_t i = 0; i < w; ++i) out[2 * i] = static_cast<uint8_t>(s[i] >> 8), out[2 * i + 1] = static_cast<uint8_t>(s[i]);
      break;
    }
    default:
      std::memcpy(out, in, w);
  }
}

// The IDAT chunks, filled by the compressor in place in the file's buffer: each
// is opened with room for kIdatBytes and closed (length, CRC) when full or at the end.
class IdatChunks {
 public:
  explicit IdatChunks(AtomicFile* f) : f_(f) {}
  // Room for the compressor's output.
  Status room(uint8_t** out, uint32_t* avail) {
    if (chunk_ && used_ == kIdatBytes) SACCADE_RETURN_IF_ERROR(close());
    if (!chunk_) {
      auto space = f_->space(12 + kIdatBytes);
      if (!space.ok()) return space.status();
      chunk_ = reinterpret_cast<uint8_t*>(*space);
      used_ = 0;
    }
    *out = chunk_ + 8 + used_;
    *avail = static_cast<uint32_t>(kIdatBytes - used_);
    return Status::Ok();
  }
  void produced(size_t n) { used_ += n; }
  Status close() {
    if (!chunk_) return Status::Ok();
    uint8_t* c = chunk_;
    chunk_ = nullptr;
    if (used_ == 0) return Status::Ok();  // nothing was put in it: no chunk
    FinishChunk(c, "IDAT", used_);
    return f_->commit_space(12 + used_);
  }

 private:
  AtomicFile* f_;
  uint8_t* chunk_ = nullptr;
  size_t used_ = 0;
};

}  // namespace

Status WritePng(const std::string& path, const cv::Mat& image, const PngOptions& options) {
  int channels = 0, depth = 8;
  uint8_t colour = 0;
  switch (image.type()) {
    case CV_8UC1: channels = 1, colour = 0; break;
    case CV_8UC3: channels = 3, colour = 2; break;
    case CV_8UC4: channels = 4, colour = 6; break;
    case CV_16UC1: channels = 1, colour = 0, depth = 16; break;
    default:
      return Status::InvalidArgument("cannot write " + path + " as PNG: images of " +
                                     std::to_string(image.channels()) + " channel(s) of OpenCV depth " +
                                     std::to_string(image.depth()) + " are not written (8-bit grey, BGR, BGRA or 16-bit grey are)");
  }
  if (image.empty()) return Status::InvalidArgument("cannot write " + path + " as PNG: the image is empty");
  const size_t row_bytes = static_cast<size_t>(image.cols) * static_cast<size_t>(channels * depth / 8);

  AtomicFile::Options fo;
  fo.durable = false;  // as an image writer's: written once, not a record to survive a power cut
  fo.direct = options.past_page_cache;
  AtomicFile f(path, fo);
  SACCADE_RETURN_IF_ERROR(f.open());
  SACCADE_RETURN_IF_ERROR(f.write(kSignature, sizeof kSignature));
  uint8_t ihdr[13];
  PutU32(ihdr, static_cast<uint32_t>(image.cols));
  PutU32(ihdr + 4, static_cast<uint32_t>(image.rows));
  ihdr[8] = static_cast<uint8_t>(depth), ihdr[9] = colour;
  ihdr[10] = 0, ihdr[11] = 0, ihdr[12] = 0;  // deflate, adaptive filtering, no interlace
  SACCADE_RETURN_IF_ERROR(WriteChunk(&f, "IHDR", ihdr, sizeof ihdr));

  // Each band of rows filtered, then handed to the compressor.
  const size_t rows_per_band = std::max<size_t>(1, kBandBytes / (row_bytes + 1));
  std::vector<uint8_t> band(rows_per_band * (row_bytes + 1)), above(row_bytes, 0), row(row_bytes);
  const auto filter_band = [&](size_t y0, size_t y1) {
    uint8_t* b = band.data();
    for (size_t y = y0; y < y1; ++y, b += row_bytes + 1) {
      PngRow(image, static_cast<int>(y), row.data());
      b[0] = kFilterUp;
      for (size_t i = 0; i < row_bytes; ++i) b[1 + i] = static_cast<uint8_t>(row[i] - above[i]);
      std::swap(row, above);
    }
    return static_cast<size_t>(b - band.data());
  };
  IdatChunks idat(&f);
  const size_t rows = static_cast<size_t>(image.rows);
  if (options.literals_only) {
    // The zlib stream (RFC 1950) made here: its header (deflate, 32 KB window, the
    // fastest level's flag), one block of literals per band, the Adler-32 of the rows.
    std::vector<uint8_t> z = {0x78, 0x01};
    LiteralDeflater deflater;
    uint32_t adler = 1;
    for (size_t y0 = 0; y0 < rows; y0 += rows_per_band) {
      const size_t y1 = std::min(rows, y0 + rows_per_band), n = filter_band(y0, y1);
      adler = isal_adler32(adler, band.data(), n);
      deflater.add_block(band.data(), n, y1 == rows, &z);
      if (y1 == rows) {
        const size_t at = z.size();
        z.resize(at + 4);
        PutU32(&z[at], adler);
      }
      for (size_t at = 0; at < z.size();) {
        uint8_t* out = nullptr;
        uint32_t avail = 0;
        SACCADE_RETURN_IF_ERROR(idat.room(&out, &avail));
        const size_t k = std::min<size_t>(avail, z.size() - at);
        std::memcpy(out, &z[at], k);
        idat.produced(k);
        at += k;
      }
      z.clear();
    }
  } else {
    auto stream = std::make_unique<isal_zstream>();
    isal_deflate_init(stream.get());
    std::vector<uint8_t> level_buf(ISAL_DEF_LVL1_DEFAULT);
    stream->level = 1;
    stream->level_buf = level_buf.data();
    stream->level_buf_size = static_cast<uint32_t>(level_buf.size());
    stream->gzip_flag = IGZIP_ZLIB;
    stream->flush = NO_FLUSH;
    for (size_t y0 = 0; y0 < rows; y0 += rows_per_band) {
      const size_t y1 = std::min(rows, y0 + rows_per_band);
      const bool last = y1 == rows;
      stream->next_in = band.data();
      stream->avail_in = static_cast<uint32_t>(filter_band(y0, y1));
      stream->end_of_stream = last ? 1 : 0;
      while (stream->avail_in > 0 || (last && stream->internal_state.state != ZSTATE_END)) {
        uint8_t* out = nullptr;
        uint32_t avail = 0;
        SACCADE_RETURN_IF_ERROR(idat.room(&out, &avail));
        stream->next_out = out;
        stream->avail_out = avail;
        if (const int r = isal_deflate(stream.get()); r != COMP_OK)
          return Status::Failure("cannot write " + path +
                                 ": the deflate compressor failed (ISA-L code " +
                                 std::to_string(r) + ")");
        idat.produced(avail - stream->avail_out);
      }
    }
  }
  SACCADE_RETURN_IF_ERROR(idat.close());
  SACCADE_RETURN_IF_ERROR(WriteChunk(&f, "IEND", nullptr, 0));
  return f.commit();
}

}  // namespace saccade::io
