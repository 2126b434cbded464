// A .sxc cache file opened as an input of its own (info, convert), and the
// sniffing rule that recognises one.
#include <cstring>

#include "engine/io/native_cache.h"
#include "engine/io/reader.h"
#include "engine/io/readers.h"
#include "engine/io/reader_util.h"

namespace saccade::io {

namespace {

class CacheFileReader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    auto rec = MapCache(path, nullptr);
    if (!rec.ok()) return rec.status();
    std::unique_ptr<CacheFileReader> r(new CacheFileReader());
    r->rec_ = std::move(rec).value();
    r->salvage_ = opts.salvage;
    r->info_ = r->rec_->info;
    r->info_.path = path;
    r->info_.streams.clear();  // recomputed by whoever decodes
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const EventSpan all = rec_->events.span();
    constexpr size_t kChunk = 1 << 20;
    // Mapping checks the header and the index only (re-opening stays instant); read
    // as an input, the events themselves must keep the readers' contract too.
    const uint32_t w = static_cast<uint32_t>(info_.width), h = static_cast<uint32_t>(info_.height);
    int64_t last = INT64_MIN;
    for (size_t pos = 0; pos < all.size(); pos += kChunk) {
      EventSpan part = all.subspan(pos, kChunk);
      for (size_t i = 0; i < part.size(); ++i) {
        const Event& e = part[i];
        const bool outside = w > 0 && h > 0 && (e.x >= w || e.y >= h);
        if (e.t_us >= last && !outside) {
          last = e.t_us;
          continue;
        }
        const uint64_t k = pos + i;
        const Status damage = Status::BadInput(
            info_.path + ": damaged cache file: event " + std::to_string(k) + " at byte " +
            std::to_string(kCacheHeaderBytes + k * sizeof(Event)) +
            (outside ? " lies outside the " + std::to_string(w) + "x" + std::to_string(h) + " sensor"
                     : " goes back in time (" + std::to_string(e.t_us) + " us after " + std::to_string(last) + ")"));
        part = part.subspan(0, i);
        if (!part.empty()) SACCADE_RETURN_IF_ERROR(sink.on_events(part.data(), part.size()));
        return DamageOrSalvage(damage, salvage_, k, &info_);
      }
      SACCADE_RETURN_IF_ERROR(sink.on_events(part.data(), part.size()));
      if (!rec_->subpixel_xy.empty()) SACCADE_RETURN_IF_ERROR(sink.on_subpixel(rec_->subpixel_xy.data() + 2 * pos, part.size()));
      if (!progress.report(static_cast<double>(pos + part.size()) / all.size(), "copying"))
        return Status::Cancelled(info_.path + ": reading cancelled");
    }
    SACCADE_RETURN_IF_ERROR(sink.on_triggers(rec_->triggers.data(), rec_->triggers.size()));
    return sink.on_imu(rec_->imu.data(), rec_->imu.size());
  }

 private:
  CacheFileReader() = default;
  std::unique_ptr<Recording> rec_;
  bool salvage_ = false;
};

}  // namespace

ReaderFormat CacheReaderFormat() {
  ReaderFormat f;
  f.name = "sxc";
  f.description = "Saccade native cache";
  f.extensions = {kCacheExtension};
  f.sniff = [](const std::string& head) { return head.size() >= 8 && std::memcmp(head.data(), kCacheMagic, 8) == 0; };
  f.create = CacheFileReader::Create;
  return f;
}

}  // namespace saccade::io
