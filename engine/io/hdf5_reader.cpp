// HDF5 event files. Layouts recognised (see docs/FORMATS.md):
//   Saccade export  /events/{t,x,y,p} + root attributes saccade_version, width, height
//   DSEC            /events/{t,x,y,p}, /t_offset (added to t), /ms_to_idx
//   M3ED            /prophesee/left/{t,x,y,p}
//   MVSEC           /davis/left/events, N x 4 float64 [x, y, t (s), p]
//   Prophesee       /CD/events compound {x, y, p, t} (ECF-compressed: needs a plugin)
#include <algorithm>
#include <cmath>

#include "engine/io/hdf5_util.h"
#include "engine/io/isolated_reader.h"
#include "engine/io/reader.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

using h5::Handle;

enum class Layout { kColumns, kMvsec, kProphesee };

class Hdf5Reader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    h5::SilenceErrors();
    std::unique_ptr<Hdf5Reader> r(new Hdf5Reader());
    r->opts_ = opts;
    r->info_.path = path;
    r->file_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    if (!r->file_.valid()) return Status::BadInput(path + ": not a readable HDF5 file (damaged or truncated?)");
    SACCADE_RETURN_IF_ERROR(r->detect(path));
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    switch (layout_) {
      case Layout::kColumns: {
        SACCADE_RETURN_IF_ERROR(decode_columns(sink, progress));
        return decode_side_streams(sink);
      }
      case Layout::kMvsec: return decode_mvsec(sink, progress);
      case Layout::kProphesee: return decode_prophesee(sink, progress);
    }
    return Status::Ok();
  }

 private:
  Hdf5Reader() = default;

  Status open_dataset(const std::string& name, Handle* out) {
    if (!h5::Exists(file_.get(), name))
      return Status::BadInput(info_.path + ": HDF5 " + info_.format + " layout lacks the dataset " + name);
    *out = Handle(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT));
    if (!out->valid()) return Status::BadInput(info_.path + ": cannot open HDF5 dataset " + name);
    const std::string missing = h5::MissingFilters(out->get(), name);
    if (!missing.empty()) return Status::Unsupported(info_.path + ": " + missing);
    const std::string short_storage = h5::StorageMismatch(out->get(), name);
    if (!short_storage.empty()) return Status::BadInput(info_.path + ": damaged HDF5: " + short_storage);
    return Status::Ok();
  }

  Status detect(const std::string& path) {
    const hid_t f = file_.get();
    long long v = 0;
    if (h5::Exists(f, "/CD/events")) {
      layout_ = Layout::kProphesee;
      info_.format = "hdf5-prophesee";
      SACCADE_RETURN_IF_ERROR(open_dataset("/CD/events", &cd_));
      return Status::Ok();
    }
    std::string group;
    if (h5::Exists(f, "/events/t")) {
      group = "/events/";
      const bool saccade = h5::ReadIntAttribute(f, "saccade_version", &v);
      info_.format = saccade ? "hdf5-saccade" : "hdf5-dsec";
      long long w = 0, h = 0;
      if (h5::ReadIntAttribute(f, "width", &w) && h5::ReadIntAttribute(f, "height", &h)) {
        info_.width = static_cast<int>(w);
        info_.height = static_cast<int>(h);
      } else if (!saccade) {
        info_.width = 640;  // DSEC event cameras (Prophesee Gen3.1)
        info_.height = 480;
      }
      if (h5::Exists(f, "/t_offset")) {
        Handle ds(H5Dopen2(f, "/t_offset", H5P_DEFAULT));
        long long off = 0;
        // One number: reading a longer dataset into `off` would write past it.
        const long long values = ds.valid() ? h5::Elements(ds.get()) : 1;
        if (values != 1)
          return Status::BadInput(path + ": /t_offset holds " + std::to_string(values) + " values, not one");
        if (ds.valid() && h5::StorageMismatch(ds.get(), "/t_offset").empty() &&
            H5Dread(ds.get(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &off) >= 0)
          t_offset_ = off;
        info_.metadata["t_offset_us"] = std::to_string(t_offset_);
      }
    } else if (h5::Exists(f, "/prophesee/left/t")) {
      group = "/prophesee/left/";
      info_.format = "hdf5-m3ed";
      info_.width = 1280;  // M3ED uses Prophesee EVK4 (IMX636) cameras
      info_.height = 720;
    } else if (h5::Exists(f, "/davis/left/events")) {
      layout_ = Layout::kMvsec;
      info_.format = "hdf5-mvsec";
      info_.width = 346;
      info_.height = 260;
      return open_dataset("/davis/left/events", &cd_);
    } else {
      return Status::BadInput(path + ": HDF5 file has none of the known event layouts (/events/{t,x,y,p} of Saccade "
                              "or DSEC, /prophesee/left of M3ED, /davis/left/events of MVSEC, /CD/events of "
                              "Prophesee)");
    }
    layout_ = Layout::kColumns;
    SACCADE_RETURN_IF_ERROR(open_dataset(group + "t", &t_));
    SACCADE_RETURN_IF_ERROR(open_dataset(group + "x", &x_));
    SACCADE_RETURN_IF_ERROR(open_dataset(group + "y", &y_));
    SACCADE_RETURN_IF_ERROR(open_dataset(group + "p", &p_));
    const long long n = h5::Length(t_.get());
    for (const auto* d : {&x_, &y_, &p_}) {
      if (h5::Length(d->get()) != n)
        return Status::BadInput(path + ": datasets " + group + "{t,x,y,p} differ in length");
    }
    count_ = static_cast<uint64_t>(std::max(0LL, n));
    if (opts_.width > 0) {
      info_.width = opts_.width;
      info_.height = opts_.height;
    }
    info_.metadata["group"] = group;
    return Status::Ok();
  }

  template <class T>
  Status read_slab(const Handle& ds, hid_t mem_type, hsize_t start, hsize_t n, std::vector<T>* out,
                   const char* name) {
    out->resize(n);
    Handle fspace(H5Dget_space(ds.get()));
    H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr);
    Handle mspace(H5Screate_simple(1, &n, nullptr));
    if (H5Dread(ds.get(), mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, out->data()) < 0)
      return Status::BadInput(info_.path + ": reading dataset " + std::string(name) + " at element " +
                              std::to_string(start) + " failed (damaged data?)");
    return Status::Ok();
  }

  // Shared tail of every layout: order and bounds checks with the element index.
  Status emit(EventBatch& batch, uint64_t index, int64_t t, double x, double y, double p, int64_t* last_t,
              Status* damage) {
    const uint32_t w = info_.width > 0 ? info_.width : 0xFFFFFFFFu, h = info_.height > 0 ? info_.height : 0xFFFFFFFFu;
    const long xi = std::lround(x), yi = std::lround(y);
    if (t < *last_t) {
      *damage = Status::BadInput("event " + std::to_string(index) + ": t=" + std::to_string(t) +
                                 " us is older than the previous event's t=" + std::to_string(*last_t) + " us");
      return Status::Ok();
    }
    if (xi < 0 || yi < 0 || static_cast<uint64_t>(xi) >= w || static_cast<uint64_t>(yi) >= h) {
      *damage = Status::BadInput("event " + std::to_string(index) + ": (" + std::to_string(xi) + ", " +
                                 std::to_string(yi) + ") lies outside the " + std::to_string(info_.width) + "x" +
                                 std::to_string(info_.height) + " sensor");
      return Status::Ok();
    }
    *last_t = t;
    if (batch.room() == 0) SACCADE_RETURN_IF_ERROR(batch.flush());
    batch.push(Event(t, static_cast<uint16_t>(xi), static_cast<uint16_t>(yi), p > 0 ? 1 : 0));
    return Status::Ok();
  }

  Status decode_columns(DecodeSink& sink, const Progress& progress) {
    EventBatch batch(&sink);
    std::vector<int64_t> t;
    std::vector<uint16_t> x, y;
    std::vector<int16_t> p;
    int64_t last_t = INT64_MIN;
    Status damage;
    constexpr hsize_t kSlab = 1 << 20;
    for (hsize_t start = 0; start < count_ && damage.ok(); start += kSlab) {
      const hsize_t n = std::min<hsize_t>(kSlab, count_ - start);
      SACCADE_RETURN_IF_ERROR(read_slab(t_, H5T_NATIVE_INT64, start, n, &t, "t"));
      SACCADE_RETURN_IF_ERROR(read_slab(x_, H5T_NATIVE_UINT16, start, n, &x, "x"));
      SACCADE_RETURN_IF_ERROR(read_slab(y_, H5T_NATIVE_UINT16, start, n, &y, "y"));
      SACCADE_RETURN_IF_ERROR(read_slab(p_, H5T_NATIVE_INT16, start, n, &p, "p"));
      for (hsize_t i = 0; i < n && damage.ok(); ++i)
        SACCADE_RETURN_IF_ERROR(emit(batch, start + i, t[i] + t_offset_, x[i], y[i], p[i], &last_t, &damage));
      if (!progress.report(static_cast<double>(start + n) / std::max<uint64_t>(1, count_), "reading"))
        return CancelledReading(info_.path);
    }
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    return batch.flush();
  }

  // A whole dataset of `n` elements of `columns` values each, or BadInput naming it.
  template <class T>
  Status read_whole(const std::string& name, hid_t mem_type, size_t n, size_t columns, std::vector<T>* out) {
    Handle ds;
    SACCADE_RETURN_IF_ERROR(open_dataset(name, &ds));
    if (static_cast<size_t>(h5::Elements(ds.get())) != n * columns)
      return Status::BadInput(info_.path + ": HDF5 dataset " + name + " holds " + std::to_string(h5::Elements(ds.get())) +
                              " values, not " + std::to_string(n * columns));
    out->resize(n * columns);
    if (n > 0 && H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data()) < 0)
      return Status::BadInput(info_.path + ": cannot read HDF5 dataset " + name);
    return Status::Ok();
  }

  // The rows of a side stream: the length of its time dataset, 0 when the file has none.
  Status side_stream_rows(const char* group, const char* times, size_t* n) {
    *n = 0;
    if (!h5::Exists(file_.get(), group) || !h5::Exists(file_.get(), times)) return Status::Ok();
    Handle t;
    SACCADE_RETURN_IF_ERROR(open_dataset(times, &t));
    *n = static_cast<size_t>(h5::Elements(t.get()));
    return Status::Ok();
  }

  // Saccade's /triggers {t, id, value} and /imu {t, gyro_rad_s, accel_m_s2,
  // temperature_c}, where the file has them (times on the event clock).
  Status decode_side_streams(DecodeSink& sink) {
    size_t n = 0;
    SACCADE_RETURN_IF_ERROR(side_stream_rows("/triggers", "/triggers/t", &n));
    if (n > 0) {
      std::vector<int64_t> tt;
      std::vector<uint8_t> id, value;
      SACCADE_RETURN_IF_ERROR(read_whole("/triggers/t", H5T_NATIVE_INT64, n, 1, &tt));
      SACCADE_RETURN_IF_ERROR(read_whole("/triggers/id", H5T_NATIVE_UINT8, n, 1, &id));
      SACCADE_RETURN_IF_ERROR(read_whole("/triggers/value", H5T_NATIVE_UINT8, n, 1, &value));
      std::vector<Trigger> out(n);
      for (size_t i = 0; i < n; ++i) {
        out[i].t_us = tt[i];
        out[i].id = id[i];
        out[i].value = value[i];
      }
      SACCADE_RETURN_IF_ERROR(sink.on_triggers(out.data(), out.size()));
    }
    SACCADE_RETURN_IF_ERROR(side_stream_rows("/imu", "/imu/t", &n));
    if (n > 0) {
      std::vector<int64_t> tt;
      std::vector<float> gyro, accel, temp;
      SACCADE_RETURN_IF_ERROR(read_whole("/imu/t", H5T_NATIVE_INT64, n, 1, &tt));
      SACCADE_RETURN_IF_ERROR(read_whole("/imu/gyro_rad_s", H5T_NATIVE_FLOAT, n, 3, &gyro));
      SACCADE_RETURN_IF_ERROR(read_whole("/imu/accel_m_s2", H5T_NATIVE_FLOAT, n, 3, &accel));
      SACCADE_RETURN_IF_ERROR(read_whole("/imu/temperature_c", H5T_NATIVE_FLOAT, n, 1, &temp));
      std::vector<ImuSample> out(n);
      for (size_t i = 0; i < n; ++i) {
        out[i].t_us = tt[i];
        for (int k = 0; k < 3; ++k) {
          out[i].gyro_rad_s[k] = gyro[3 * i + k];
          out[i].accel_m_s2[k] = accel[3 * i + k];
        }
        out[i].temperature_c = temp[i];
      }
      SACCADE_RETURN_IF_ERROR(sink.on_imu(out.data(), out.size()));
    }
    return Status::Ok();
  }

  Status decode_mvsec(DecodeSink& sink, const Progress& progress) {
    Handle space(H5Dget_space(cd_.get()));
    hsize_t dims[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space.get()) != 2 || (H5Sget_simple_extent_dims(space.get(), dims, nullptr), dims[1] != 4))
      return Status::BadInput(info_.path + ": /davis/left/events must be N x 4 [x, y, t, p]");
    EventBatch batch(&sink);
    std::vector<double> buf;
    int64_t last_t = INT64_MIN;
    Status damage;
    constexpr hsize_t kRows = 1 << 18;
    for (hsize_t start = 0; start < dims[0] && damage.ok(); start += kRows) {
      const hsize_t n = std::min<hsize_t>(kRows, dims[0] - start);
      const hsize_t off[2] = {start, 0}, cnt[2] = {n, 4};
      buf.resize(n * 4);
      Handle fspace(H5Dget_space(cd_.get()));
      H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, off, nullptr, cnt, nullptr);
      Handle mspace(H5Screate_simple(2, cnt, nullptr));
      if (H5Dread(cd_.get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT, buf.data()) < 0)
        return Status::BadInput(info_.path + ": reading /davis/left/events at row " + std::to_string(start) + " failed");
      for (hsize_t i = 0; i < n && damage.ok(); ++i) {
        const double* r = &buf[4 * i];
        SACCADE_RETURN_IF_ERROR(emit(batch, start + i, std::llround(r[2] * 1e6), r[0], r[1], r[3], &last_t, &damage));
      }
      if (!progress.report(static_cast<double>(start + n) / dims[0], "reading")) return CancelledReading(info_.path);
    }
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    return batch.flush();
  }

  Status decode_prophesee(DecodeSink& sink, const Progress& progress) {
    struct Cd {
      uint16_t x, y;
      int16_t p;
      int64_t t;
    };
    Handle mt(H5Tcreate(H5T_COMPOUND, sizeof(Cd)));
    H5Tinsert(mt.get(), "x", HOFFSET(Cd, x), H5T_NATIVE_UINT16);
    H5Tinsert(mt.get(), "y", HOFFSET(Cd, y), H5T_NATIVE_UINT16);
    H5Tinsert(mt.get(), "p", HOFFSET(Cd, p), H5T_NATIVE_INT16);
    H5Tinsert(mt.get(), "t", HOFFSET(Cd, t), H5T_NATIVE_INT64);
    const long long n_all = h5::Length(cd_.get());
    EventBatch batch(&sink);
    std::vector<Cd> buf;
    int64_t last_t = INT64_MIN;
    Status damage;
    constexpr hsize_t kRows = 1 << 18;
    for (hsize_t start = 0; start < static_cast<hsize_t>(n_all) && damage.ok(); start += kRows) {
      const hsize_t n = std::min<hsize_t>(kRows, n_all - start);
      buf.resize(n);
      Handle fspace(H5Dget_space(cd_.get()));
      H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr);
      Handle mspace(H5Screate_simple(1, &n, nullptr));
      if (H5Dread(cd_.get(), mt.get(), mspace.get(), fspace.get(), H5P_DEFAULT, buf.data()) < 0)
        return Status::BadInput(info_.path + ": reading /CD/events at element " + std::to_string(start) + " failed");
      for (hsize_t i = 0; i < n && damage.ok(); ++i)
        SACCADE_RETURN_IF_ERROR(emit(batch, start + i, buf[i].t, buf[i].x, buf[i].y, buf[i].p, &last_t, &damage));
      if (!progress.report(static_cast<double>(start + n) / n_all, "reading")) return CancelledReading(info_.path);
    }
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    return batch.flush();
  }

  ReadOptions opts_;
  Handle file_;
  Layout layout_ = Layout::kColumns;
  Handle t_, x_, y_, p_, cd_;
  uint64_t count_ = 0;
  int64_t t_offset_ = 0;
};

}  // namespace

ReaderFormat Hdf5ReaderFormat() {
  ReaderFormat f;
  f.name = "hdf5";
  f.description = "HDF5 events: Saccade export, DSEC, M3ED, MVSEC, Prophesee";
  f.extensions = {".h5", ".hdf5"};
  f.sniff = [](const std::string& head) {
    static const char kMagic[] = "\x89HDF\r\n\x1a\n";
    // The superblock may follow a user block of 512, 1024, 2048 ... bytes.
    for (size_t off = 0; off + 8 <= head.size(); off = off ? off * 2 : 512)
      if (head.compare(off, 8, kMagic, 8) == 0) return true;
    return false;
  };
  // libhdf5 crashes on some damaged files instead of failing: it runs in a child.
  f.create = [](const std::string& path, const ReadOptions& opts) {
    return CreateIsolatedReader(path, opts, Hdf5Reader::Create, "libhdf5");
  };
  return f;
}

}  // namespace saccade::io
