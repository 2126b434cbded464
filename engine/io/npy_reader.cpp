// NumPy .npy event arrays: a structured array with fields t, x, y, p (common
// aliases accepted; any integer or float dtype), or a plain N x 4 array whose
// columns follow --columns (default t, x, y, p). Integer t is microseconds;
// float t is seconds unless --time-unit says otherwise.
#include <cmath>

#include "engine/io/npy.h"
#include "engine/io/reader.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

class NpyEventReader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    auto file = MapInput(path);
    if (!file.ok()) return file.status();
    auto h = ParseNpyHeader((*file)->data(), (*file)->size());
    if (!h.ok()) return h.status().WithContext(path);
    std::unique_ptr<NpyEventReader> r(new NpyEventReader());
    r->file_ = *file;
    r->opts_ = opts;
    r->h_ = *h;
    NpyField cols[4];
    if (h->structured) {
      const NpyField* t = h->find({"t", "ts", "timestamp", "time"});
      const NpyField* x = h->find({"x"});
      const NpyField* y = h->find({"y"});
      const NpyField* p = h->find({"p", "polarity", "pol", "on"});
      if (!t || !x || !y || !p) {
        std::string names;
        for (const auto& f : h->fields) names += (names.empty() ? "" : ", ") + f.name;
        return Status::BadInput(path + ": structured array fields (" + names + ") do not include t, x, y and p");
      }
      cols[0] = *t, cols[1] = *x, cols[2] = *y, cols[3] = *p;
    } else {
      if (h->cols < 4)
        return Status::BadInput(path + ": a plain array needs 4 columns (t, x, y, p), has " + std::to_string(h->cols));
      const std::string order = opts.columns.empty() ? "t,x,y,p" : opts.columns;
      for (int i = 0; i < 4; ++i) {
        const char c = order[2 * i];
        NpyField f = h->fields[0];
        f.offset = static_cast<size_t>(i) * h->record_bytes;
        cols[c == 't' ? 0 : c == 'x' ? 1 : c == 'y' ? 2 : 3] = f;
      }
    }
    for (int i = 0; i < 4; ++i) r->cols_[i] = cols[i];
    const std::string unit = opts.time_unit != "auto" ? opts.time_unit : NpyIsFloat(cols[0].type) ? "s" : "us";
    r->time_scale_ = unit == "s" ? 1e6 : unit == "ms" ? 1e3 : 1.0;
    r->info_.path = path;
    r->info_.format = "npy";
    r->info_.width = opts.width;
    r->info_.height = opts.height;
    r->info_.metadata["time_unit"] = unit;
    r->info_.metadata["rows"] = std::to_string(h->rows);
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const uint8_t* base = file_->data() + h_.data_offset;
    const size_t stride = h_.record_bytes * h_.cols;
    EventBatch batch(&sink);
    std::vector<float> sub;
    int64_t last_t = INT64_MIN;
    Status damage;
    const bool float_xy = NpyIsFloat(cols_[1].type) || NpyIsFloat(cols_[2].type);
    for (uint64_t i = 0; i < h_.rows; ++i) {
      const uint8_t* rec = base + i * stride;
      const int64_t t = time_scale_ == 1.0 && !NpyIsFloat(cols_[0].type)
                            ? NpyReadInt(rec + cols_[0].offset, cols_[0].type)
                            : std::llround(NpyReadDouble(rec + cols_[0].offset, cols_[0].type) * time_scale_);
      const double x = NpyReadDouble(rec + cols_[1].offset, cols_[1].type);
      const double y = NpyReadDouble(rec + cols_[2].offset, cols_[2].type);
      const double p = NpyReadDouble(rec + cols_[3].offset, cols_[3].type);
      const auto where = [&] {
        return "byte " + std::to_string(h_.data_offset + i * stride) + " (row " + std::to_string(i) + "): ";
      };
      if (t < last_t) {
        damage = Status::BadInput(where() + "t=" + std::to_string(t) + " us is older than the previous row's t=" +
                                  std::to_string(last_t) + " us");
        break;
      }
      const long xi = std::lround(x), yi = std::lround(y);
      if (!(xi >= 0 && yi >= 0 && xi <= 65535 && yi <= 65535)) {
        damage = Status::BadInput(where() + "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside 0..65535");
        break;
      }
      last_t = t;
      if (batch.room() == 0) {
        SACCADE_RETURN_IF_ERROR(batch.flush());
        if (!sub.empty()) {
          SACCADE_RETURN_IF_ERROR(sink.on_subpixel(sub.data(), sub.size() / 2));
          sub.clear();
        }
        if (!progress.report(static_cast<double>(i) / h_.rows, "decoding")) return CancelledReading(info_.path);
      }
      batch.push(Event(t, static_cast<uint16_t>(xi), static_cast<uint16_t>(yi), p > 0 ? 1 : 0));
      if (opts_.subpixel && float_xy) {
        sub.push_back(static_cast<float>(x));
        sub.push_back(static_cast<float>(y));
      }
    }
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    SACCADE_RETURN_IF_ERROR(batch.flush());
    if (!sub.empty()) SACCADE_RETURN_IF_ERROR(sink.on_subpixel(sub.data(), sub.size() / 2));
    return Status::Ok();
  }

 private:
  NpyEventReader() = default;
  std::shared_ptr<const MappedFile> file_;
  ReadOptions opts_;
  NpyHeader h_;
  NpyField cols_[4];
  double time_scale_ = 1.0;
};

}  // namespace

ReaderFormat NpyReaderFormat() {
  ReaderFormat f;
  f.name = "npy";
  f.description = "NumPy .npy event array (fields t, x, y, p)";
  f.extensions = {".npy"};
  f.sniff = [](const std::string& head) { return head.size() >= 6 && head.compare(0, 6, "\x93NUMPY") == 0; };
  f.create = NpyEventReader::Create;
  return f;
}

}  // namespace saccade::io
