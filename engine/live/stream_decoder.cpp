#include "engine/live/stream_decoder.h"

#include <algorithm>
#include <charconv>
#include <cstring>

#include "engine/io/aedat4_format.h"
#include "engine/io/aedat4_packets.h"
#include "engine/io/aedat_legacy.h"
#include "engine/io/raw_decoders.h"
#include "engine/io/raw_header.h"

namespace saccade::live {

using io::EventBatch;
using io::ImuSample;
using io::Trigger;

Status StreamDecoder::feed(const uint8_t* data, size_t n, io::DecodeSink& sink) {
  if (start_ > 0 && start_ >= buf_.size() / 2) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buf_.insert(buf_.end(), data, data + n);
  if (!ready_) {
    size_t used = 0;
    SACCADE_RETURN_IF_ERROR(header(buf_.data() + start_, buf_.size() - start_, false, &used));
    start_ += used;
    consumed_ += used;
    if (!ready_) return Status::Ok();
  }
  // One batch for the stream's life: a piece of a few bytes must not cost a 512 kB buffer.
  if (!batch_) batch_ = std::make_unique<EventBatch>(&sink);
  EventBatch& batch = *batch_;
  batch.set_sink(&sink);
  std::vector<Trigger> triggers;
  std::vector<ImuSample> imu;
  size_t used = 0;
  const Status st = body(buf_.data() + start_, buf_.size() - start_, consumed_, &used, batch, &triggers, &imu);
  start_ += used;
  consumed_ += used;
  SACCADE_RETURN_IF_ERROR(batch.flush());
  if (!triggers.empty()) SACCADE_RETURN_IF_ERROR(sink.on_triggers(triggers.data(), triggers.size()));
  if (!imu.empty()) SACCADE_RETURN_IF_ERROR(sink.on_imu(imu.data(), imu.size()));
  return st;
}

Status StreamDecoder::finish() {
  if (!ready_) {
    size_t used = 0;
    SACCADE_RETURN_IF_ERROR(header(buf_.data() + start_, buf_.size() - start_, true, &used));
    if (!ready_) return Status::BadInput(name_ + ": the stream ended inside its header (" +
                                         std::to_string(buf_.size()) + " bytes)");
  }
  if (waiting() > 0)
    return Status::BadInput(name_ + ": byte " + std::to_string(consumed_) + ": the stream ended inside a record (" +
                            std::to_string(waiting()) + " bytes of it arrived)");
  return Status::Ok();
}

namespace {

// ---- RAW (EVT 2.0 / 2.1 / 3.0) ---------------------------------------------------

class RawStream final : public StreamDecoder {
 public:
  RawStream(const io::ReadOptions& opts, const std::string& name) {
    opts_ = opts;
    name_ = name;
  }

 protected:
  Status header(const uint8_t* d, size_t n, bool at_end, size_t* used) override {
    const io::RawHeader h = io::ParseRawHeader(d, n);
    const bool closed = h.has_end || (h.data_offset + 2 <= n && !(d[h.data_offset] == '%' && d[h.data_offset + 1] == ' '));
    if (!closed && !at_end && n < (64u << 10)) return Status::Ok();
    io::RawEncoding enc = io::RawEncoding::kUnknown;
    SACCADE_RETURN_IF_ERROR(io::RawInfoFromHeader(h, opts_, name_, &enc, &info_));
    const auto gen = h.keys.find("generator");
    dec_ = io::MakeRawDecoder(enc, info_.width, info_.height, gen != h.keys.end() && gen->second == "saccade");
    *used = h.data_offset;
    ready_ = true;
    return Status::Ok();
  }
  Status body(const uint8_t* d, size_t n, uint64_t offset, size_t* used, EventBatch& batch,
              std::vector<Trigger>* triggers, std::vector<ImuSample>*) override {
    const size_t wb = dec_->word_bytes();
    const size_t whole = n / wb * wb;
    const size_t before = batch.emitted();
    (void)before;
    const Status st = dec_->decode(d, whole, offset, batch);
    *used = st.ok() ? whole : 0;
    if (!dec_->triggers.empty()) {
      triggers->insert(triggers->end(), dec_->triggers.begin(), dec_->triggers.end());
      dec_->triggers.clear();
    }
    return st;
  }

 private:
  std::unique_ptr<io::RawDecoder> dec_;
};

// ---- AEDAT 4.0 (file, or DV's network framing without the magic) -----------------

class Aedat4Stream final : public StreamDecoder {
 public:
  Aedat4Stream(const io::ReadOptions& opts, const std::string& name) {
    opts_ = opts;
    name_ = name;
  }

 protected:
  Status header(const uint8_t* d, size_t n, bool, size_t* used) override {
    const bool magic = n >= io::kAedat4MagicBytes && std::memcmp(d, io::kAedat4Magic, io::kAedat4MagicBytes) == 0;
    const size_t skip = magic ? io::kAedat4MagicBytes : 0;
    if (n < skip + 4) return Status::Ok();
    uint32_t hlen;
    std::memcpy(&hlen, d + skip, 4);
    if (hlen > (16u << 20)) return Status::BadInput(name_ + ": byte " + std::to_string(skip) + ": IOHeader claims " +
                                                    std::to_string(hlen) + " bytes: not an AEDAT 4.0 stream");
    if (n < skip + 4 + hlen) return Status::Ok();
    std::vector<uint8_t> h(io::kAedat4Magic, io::kAedat4Magic + io::kAedat4MagicBytes);
    h.insert(h.end(), d + skip, d + skip + 4 + hlen);
    auto parsed = io::ParseAedat4Header(h.data(), h.size());
    if (!parsed.ok()) return parsed.status().WithContext(name_);
    header_ = std::move(parsed).value();
    info_.path = name_;
    info_.format = "aedat4";
    for (const auto& s : header_.streams) {
      if (s.type == "EVTS" && event_stream_ < 0) {
        event_stream_ = s.id;
        info_.width = opts_.width > 0 ? opts_.width : s.size_x;
        info_.height = opts_.height > 0 ? opts_.height : s.size_y;
        if (!s.source.empty()) info_.metadata["source"] = s.source;
      }
    }
    if (event_stream_ < 0) return Status::BadInput(name_ + ": the stream description lists no event stream");
    packets_ = std::make_unique<io::Aedat4PacketDecoder>(&header_, event_stream_, info_.width, info_.height);
    *used = skip + 4 + hlen;
    ready_ = true;
    return Status::Ok();
  }
  Status body(const uint8_t* d, size_t n, uint64_t offset, size_t* used, EventBatch& batch,
              std::vector<Trigger>* triggers, std::vector<ImuSample>* imu) override {
    size_t pos = 0;
    Status st;
    while (n - pos >= 8) {
      int32_t id, bytes;
      std::memcpy(&id, d + pos, 4);
      std::memcpy(&bytes, d + pos + 4, 4);
      // A file's FileDataTable (written when the file is closed) or a stream's
      // garbage: not a packet of a listed stream. It waits; finish() reports it.
      if (!header_.stream(id)) break;
      if (bytes < 0 || bytes > (256 << 20)) {
        st = Status::BadInput(name_ + ": byte " + std::to_string(offset + pos) + ": packet of stream " +
                              std::to_string(id) + " claims " + std::to_string(bytes) + " bytes: damaged");
        break;
      }
      if (n - pos - 8 < static_cast<size_t>(bytes)) break;  // the rest of the packet is on its way
      st = packets_->decode(id, d + pos + 8, static_cast<size_t>(bytes), offset + pos, batch);
      if (!st.ok()) {
        st = st.WithContext(name_);
        break;
      }
      pos += 8 + static_cast<size_t>(bytes);
    }
    *used = pos;
    triggers->swap(packets_->triggers);
    imu->swap(packets_->imu);
    packets_->triggers.clear();
    packets_->imu.clear();
    return st;
  }

 private:
  io::Aedat4Header header_;
  int event_stream_ = -1;
  std::unique_ptr<io::Aedat4PacketDecoder> packets_;
};

// ---- AEDAT 2.0 (jAER) --------------------------------------------------------------

class Aedat2Stream final : public StreamDecoder {
 public:
  Aedat2Stream(const io::ReadOptions& opts, const std::string& name) {
    opts_ = opts;
    name_ = name;
  }

 protected:
  Status header(const uint8_t* d, size_t n, bool at_end, size_t* used) override {
    const io::AedatTextHeader h = io::ParseAedatTextHeader(d, n);
    // The header ends at the first line not starting with '#'; wait for it (and
    // for some records, which tell a DVS128's 16-bit addresses from a DAVIS's).
    if (!at_end && (h.data_offset >= n || n - h.data_offset < 8)) return Status::Ok();
    if (h.version != "2.0") return Status::BadInput(name_ + ": byte 0: not a jAER AEDAT 2.0 stream");
    io::JaerChip chip = io::ChipFromHeader(h);
    if (!chip.name.empty()) info_.metadata["chip"] = chip.name;
    io::JaerLayout layout = chip.layout;
    info_.width = chip.width;
    info_.height = chip.height;
    if (opts_.width > 0) {
      info_.width = opts_.width;
      info_.height = opts_.height;
      if (layout == io::JaerLayout::kUnknown)
        layout = opts_.width == 128 && opts_.height == 128 ? io::JaerLayout::kDvs128 : io::JaerLayout::kDavis;
    }
    if (layout == io::JaerLayout::kUnknown) {
      if (!chip.name.empty())
        return Status::BadInput(name_ + ": chip class '" + chip.name +
                                "' is not one Saccade knows the sensor of: give --size WIDTHxHEIGHT");
      uint32_t max_a = 0;
      for (size_t o = h.data_offset; o + 8 <= n; o += 8)
        max_a = std::max(max_a, (uint32_t{d[o]} << 24) | (uint32_t{d[o + 1]} << 16) | (uint32_t{d[o + 2]} << 8) | d[o + 3]);
      if (max_a > 0xFFFFu)
        return Status::BadInput(name_ + ": the header names no chip class and the addresses are not a DVS128's: give "
                                        "--size WIDTHxHEIGHT");
      layout = io::JaerLayout::kDvs128;
      info_.width = info_.height = 128;
      info_.metadata["chip"] = "DVS128 (no chip class in the header; 16-bit addresses)";
    }
    info_.path = name_;
    info_.format = "aedat2";
    info_.metadata["address_layout"] = layout == io::JaerLayout::kDvs128 ? "dvs128" : "davis";
    dec_ = std::make_unique<io::Aedat2RecordDecoder>(layout, info_.width, info_.height);
    *used = std::min(h.data_offset, n);
    ready_ = true;
    return Status::Ok();
  }
  Status body(const uint8_t* d, size_t n, uint64_t offset, size_t* used, EventBatch& batch,
              std::vector<Trigger>* triggers, std::vector<ImuSample>*) override {
    const size_t whole = n / 8 * 8;
    const Status st = dec_->decode(d, whole, offset, batch);
    *used = st.ok() ? whole : 0;
    triggers->swap(dec_->triggers);
    dec_->triggers.clear();
    return st.ok() ? st : st.WithContext(name_);
  }

 private:
  std::unique_ptr<io::Aedat2RecordDecoder> dec_;
};

// ---- CSV: t,x,y,p lines (integer microseconds) ------------------------------------

class CsvStream final : public StreamDecoder {
 public:
  CsvStream(const io::ReadOptions& opts, const std::string& name) {
    opts_ = opts;
    name_ = name;
  }

 protected:
  Status header(const uint8_t* d, size_t n, bool at_end, size_t* used) override {
    if (opts_.width <= 0 || opts_.height <= 0)
      return Status::InvalidArgument(name_ + ": a CSV stream does not carry the sensor size: give --size WIDTHxHEIGHT");
    const uint8_t* nl = static_cast<const uint8_t*>(std::memchr(d, '\n', n));
    if (!nl && !at_end) return Status::Ok();
    std::string first(reinterpret_cast<const char*>(d), nl ? static_cast<size_t>(nl - d) : n);
    std::string cols = opts_.columns.empty() ? "t,x,y,p" : opts_.columns;
    size_t skip = 0;
    const bool named = std::any_of(first.begin(), first.end(), [](char c) { return std::isalpha(static_cast<unsigned char>(c)); });
    if (named && first[0] != '#' && first[0] != '%') {
      if (opts_.columns.empty()) cols = first;
      skip = nl ? static_cast<size_t>(nl - d) + 1 : n;
    }
    SACCADE_RETURN_IF_ERROR(columns(cols));
    info_.path = name_;
    info_.format = "csv";
    info_.width = opts_.width;
    info_.height = opts_.height;
    *used = skip;
    ready_ = true;
    return Status::Ok();
  }
  Status body(const uint8_t* d, size_t n, uint64_t offset, size_t* used, EventBatch& batch, std::vector<Trigger>*,
              std::vector<ImuSample>*) override {
    size_t pos = 0;
    while (pos < n) {
      const uint8_t* nl = static_cast<const uint8_t*>(std::memchr(d + pos, '\n', n - pos));
      if (!nl) break;
      const size_t end = static_cast<size_t>(nl - d);
      Status st = line(reinterpret_cast<const char*>(d + pos), end - pos, offset + pos, batch);
      if (!st.ok()) {
        *used = pos;
        return st;
      }
      pos = end + 1;
    }
    *used = pos;
    return Status::Ok();
  }

 private:
  Status columns(const std::string& spec) {
    int k = 0;
    size_t b = 0;
    while (b <= spec.size()) {
      size_t e = spec.find(',', b);
      if (e == std::string::npos) e = spec.size();
      std::string c = spec.substr(b, e - b);
      c.erase(std::remove_if(c.begin(), c.end(), [](char ch) { return std::isspace(static_cast<unsigned char>(ch)); }), c.end());
      std::transform(c.begin(), c.end(), c.begin(), [](unsigned char ch) { return std::tolower(ch); });
      if (c == "t" || c == "ts" || c == "time" || c == "timestamp") col_[0] = k;
      else if (c == "x") col_[1] = k;
      else if (c == "y") col_[2] = k;
      else if (c == "p" || c == "pol" || c == "polarity") col_[3] = k;
      ++k;
      b = e + 1;
    }
    for (int c : col_)
      if (c < 0) return Status::BadInput(name_ + ": the columns '" + spec + "' do not name t, x, y and p");
    ncols_ = k;
    return Status::Ok();
  }
  Status line(const char* s, size_t n, uint64_t offset, EventBatch& batch) {
    if (n > 0 && s[n - 1] == '\r') --n;
    if (n == 0 || s[0] == '#' || s[0] == '%') return Status::Ok();
    int64_t v[8] = {0};
    const char* p = s;
    const char* end = s + n;
    for (int k = 0; k < ncols_ && k < 8; ++k) {
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      auto r = std::from_chars(p, end, v[k]);
      if (r.ec != std::errc())
        return Status::BadInput(name_ + ": byte " + std::to_string(offset) + ": line '" +
                                std::string(s, std::min<size_t>(n, 60)) + "' is not " + std::to_string(ncols_) +
                                " integers");
      p = r.ptr;
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      if (p < end && (*p == ',' || *p == ';')) ++p;
    }
    const int64_t t = v[col_[0]], x = v[col_[1]], y = v[col_[2]], pol = v[col_[3]];
    if (x < 0 || y < 0 || x >= info_.width || y >= info_.height)
      return Status::BadInput(name_ + ": byte " + std::to_string(offset) + ": event at (" + std::to_string(x) + ", " +
                              std::to_string(y) + ") lies outside the " + std::to_string(info_.width) + "x" +
                              std::to_string(info_.height) + " sensor");
    if (t < last_t_)
      return Status::BadInput(name_ + ": byte " + std::to_string(offset) + ": event at t=" + std::to_string(t) +
                              " us is older than the one before it at t=" + std::to_string(last_t_) + " us");
    last_t_ = t;
    if (batch.room() == 0) SACCADE_RETURN_IF_ERROR(batch.flush());
    batch.push(Event(t, static_cast<uint16_t>(x), static_cast<uint16_t>(y), pol > 0 ? 1 : 0));
    return Status::Ok();
  }

  int col_[4] = {-1, -1, -1, -1};
  int ncols_ = 0;
  int64_t last_t_ = INT64_MIN;
};

bool IsRawEncodingName(const std::string& f) {
  return f == "evt2" || f == "evt21" || f == "evt21-legacy" || f == "evt3" || f == "raw";
}

}  // namespace

Result<std::unique_ptr<StreamDecoder>> MakeStreamDecoder(const std::string& head, const io::ReadOptions& opts,
                                                         const std::string& name) {
  std::string f = opts.format;
  if (f == "auto") {
    if (head.size() >= 2 && head[0] == '%' && head[1] == ' ') f = "raw";
    else if (head.rfind(io::kAedat4Magic, 0) == 0) f = "aedat4";
    else if (head.rfind("#!AER-DAT2", 0) == 0) f = "aedat2";
    else if (head.size() >= 12 && head.compare(8, 4, "IOHE") == 0) f = "aedat4";
    else if (!head.empty() && std::all_of(head.begin(), head.end(), [](char c) {
               return c == '\n' || c == '\r' || c == '\t' || (c >= 32 && c < 127);
             }))
      f = "csv";
  }
  if (IsRawEncodingName(f)) return std::unique_ptr<StreamDecoder>(new RawStream(opts, name));
  if (f == "aedat4") return std::unique_ptr<StreamDecoder>(new Aedat4Stream(opts, name));
  if (f == "aedat2" || f == "aedat") return std::unique_ptr<StreamDecoder>(new Aedat2Stream(opts, name));
  if (f == "csv" || f == "text") return std::unique_ptr<StreamDecoder>(new CsvStream(opts, name));
  if (f == "auto") {
    std::string hex;
    static const char* kHex = "0123456789abcdef";
    for (size_t i = 0; i < std::min<size_t>(head.size(), 16); ++i) {
      hex += kHex[static_cast<uint8_t>(head[i]) >> 4];
      hex += kHex[static_cast<uint8_t>(head[i]) & 15];
      hex += ' ';
    }
    return Status::BadInput(name + ": byte 0: the stream is none of RAW (a '% ' header), AEDAT 4.0, AEDAT 2.0 or CSV "
                            "(first bytes: " + hex + "); a RAW stream without a header needs --format evt2 or evt3");
  }
  return Status::InvalidArgument(name + ": format '" + f + "' cannot be read as a stream (raw, evt2, evt21, evt3, "
                                 "aedat4, aedat2 or csv)");
}

}  // namespace saccade::live
