// A .sxc cache file opened as an input of its own (info, convert), and the
// sniffing rule that recognises one.
#include <cstring>

#include "engine/io/native_cache.h"
#include "engine/io/reader.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

class CacheFileReader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions&) {
    auto rec = MapCache(path, nullptr);
    if (!rec.ok()) return rec.status();
    std::unique_ptr<CacheFileReader> r(new CacheFileReader());
    r->rec_ = std::move(rec).value();
    r->info_ = r->rec_->info;
    r->info_.path = path;
    r->info_.streams.clear();  // recomputed by whoever decodes
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const EventSpan all = rec_->events.span();
    constexpr size_t kChunk = 1 << 20;
    for (size_t pos = 0; pos < all.size(); pos += kChunk) {
      const EventSpan part = all.subspan(pos, kChunk);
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
