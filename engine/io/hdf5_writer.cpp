// The Saccade HDF5 writer: DSEC's layout (/events/{t,x,y,p}, /ms_to_idx,
// /t_offset) plus geometry attributes, /triggers and /imu. Events go out in
// slabs of a million, column by column, so memory stays bounded and the file is
// written at close to the system's copy speed; compression is optional.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "engine/io/hdf5_util.h"
#include "engine/io/writers.h"

namespace saccade::io {

namespace {

using h5::Handle;

constexpr hsize_t kSlab = hsize_t{1} << 20;  // events per write, and per chunk when compressed
constexpr H5Z_filter_t kLz4Filter = 32004, kBloscFilter = 32001;

// The system's reason for the last failure inside libhdf5, if it left one in errno
// (writers clear errno before each step, so it is not a stale one).
std::string SystemReason() { return errno != 0 ? std::string(": ") + std::strerror(errno) : std::string(); }

Status H5Fail(const std::string& path, const std::string& what) {
  return Status::IoError("writing HDF5 " + path + ": " + what + " failed" + SystemReason());
}

// The dataset creation properties of a `rows` x `cols` dataset under `compression`.
Result<Handle> CreationProperties(const std::string& compression, hsize_t rows, hsize_t cols, size_t elem_bytes,
                                  const std::string& path) {
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (compression == "none" || rows == 0) return dcpl;  // contiguous
  const hsize_t chunk[2] = {std::min(rows, kSlab), cols};
  H5Pset_chunk(dcpl.get(), cols > 1 ? 2 : 1, chunk);
  if (compression == "gzip") {
    H5Pset_shuffle(dcpl.get());
    H5Pset_deflate(dcpl.get(), 1);
  } else if (compression == "lz4") {
    if (!h5::FilterAvailable(kLz4Filter))
      return Status::Unsupported(path + ": the HDF5 LZ4 filter plugin (32004) is not installed (Debian: hdf5-filter-plugin)");
    H5Pset_filter(dcpl.get(), kLz4Filter, H5Z_FLAG_MANDATORY, 0, nullptr);
  } else if (compression == "zstd") {
    if (!h5::FilterAvailable(kBloscFilter))
      return Status::Unsupported(path + ": the HDF5 Blosc filter plugin (32001) is not installed "
                                 "(Debian: hdf5-filter-plugin-blosc-serial)");
    // Blosc's parameters: four it fills in itself, then level 5, byte shuffle, zstd (code 5).
    const unsigned cd[7] = {0, 0, static_cast<unsigned>(elem_bytes), 0, 5, 1, 5};
    H5Pset_filter(dcpl.get(), kBloscFilter, H5Z_FLAG_MANDATORY, 7, cd);
  }
  return dcpl;
}

// A 1-D (or N x cols) dataset written in one go (the side streams: small).
template <class T>
Status WriteDataset(hid_t loc, const char* name, hid_t type, const T* data, hsize_t rows, hsize_t cols,
                    const std::string& compression, const std::string& path) {
  errno = 0;
  const int rank = cols > 1 ? 2 : 1;
  const hsize_t dims[2] = {rows, cols};
  Handle space(H5Screate_simple(rank, dims, nullptr));
  auto dcpl = CreationProperties(compression, rows, cols, sizeof(T), path);
  if (!dcpl.ok()) return dcpl.status();
  Handle ds(H5Dcreate2(loc, name, type, space.get(), H5P_DEFAULT, dcpl->get(), H5P_DEFAULT));
  if (!ds.valid()) return H5Fail(path, std::string("creating dataset ") + name);
  if (rows > 0 && H5Dwrite(ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    return H5Fail(path, std::string("writing dataset ") + name);
  return Status::Ok();
}

Status IntAttribute(hid_t obj, const char* name, long long v, const std::string& path) {
  errno = 0;
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(obj, name, H5T_NATIVE_LLONG, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.get(), H5T_NATIVE_LLONG, &v) < 0) return H5Fail(path, std::string("attribute ") + name);
  return Status::Ok();
}

// One column of /events, created at its full length and written slab by slab.
struct Column {
  Handle ds;
  hid_t type;
  const char* name;
};

Status WriteEvents(hid_t file, const EventSpan& ev, int64_t t_offset, const std::string& compression,
                   const std::string& path, const Progress& progress) {
  Handle g(H5Gcreate2(file, "/events", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!g.valid()) return H5Fail(path, "group /events");
  const hsize_t n = ev.size();
  Column cols[4] = {{Handle(), H5T_NATIVE_INT64, "t"}, {Handle(), H5T_NATIVE_UINT16, "x"},
                    {Handle(), H5T_NATIVE_UINT16, "y"}, {Handle(), H5T_NATIVE_UINT8, "p"}};
  const size_t elem[4] = {8, 2, 2, 1};
  Handle space(H5Screate_simple(1, &n, nullptr));
  for (int c = 0; c < 4; ++c) {
    errno = 0;
    auto dcpl = CreationProperties(compression, n, 1, elem[c], path);
    if (!dcpl.ok()) return dcpl.status();
    cols[c].ds = Handle(H5Dcreate2(g.get(), cols[c].name, cols[c].type, space.get(), H5P_DEFAULT, dcpl->get(), H5P_DEFAULT));
    if (!cols[c].ds.valid()) return H5Fail(path, std::string("creating dataset /events/") + cols[c].name);
  }
  std::vector<int64_t> t(std::min(n, kSlab));
  std::vector<uint16_t> x(t.size()), y(t.size());
  std::vector<uint8_t> p(t.size());
  for (hsize_t at = 0; at < n; at += kSlab) {
    const hsize_t k = std::min(kSlab, n - at);
    for (hsize_t i = 0; i < k; ++i) {
      const Event& e = ev[at + i];
      t[i] = e.t_us - t_offset;
      x[i] = e.x;
      y[i] = e.y;
      p[i] = e.polarity ? 1 : 0;
    }
    const void* data[4] = {t.data(), x.data(), y.data(), p.data()};
    Handle mem(H5Screate_simple(1, &k, nullptr));
    for (int c = 0; c < 4; ++c) {
      errno = 0;
      Handle file_space(H5Dget_space(cols[c].ds.get()));
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &at, nullptr, &k, nullptr);
      if (H5Dwrite(cols[c].ds.get(), cols[c].type, mem.get(), file_space.get(), H5P_DEFAULT, data[c]) < 0)
        return H5Fail(path, std::string("writing dataset /events/") + cols[c].name);
    }
    if (!progress.report(0.9 * static_cast<double>(at + k) / n, "writing HDF5")) return Status::Cancelled("writing cancelled");
  }
  return Status::Ok();
}

}  // namespace

Status WriteHdf5(const std::string& path, const WriteInput& in, const WriteOptions& options, const Progress& progress) {
  SACCADE_RETURN_IF_ERROR(options.Check());
  h5::SilenceErrors();
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  struct Cleanup {
    std::string p;
    bool keep = false;
    ~Cleanup() {
      if (!keep) ::unlink(p.c_str());
    }
  } cleanup{tmp};
  const std::string& z = options.compression;
  {
    errno = 0;
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    if (!file.valid()) return Status::IoError("cannot create HDF5 file " + tmp + SystemReason());
    SACCADE_RETURN_IF_ERROR(IntAttribute(file.get(), "saccade_version", 1, path));
    SACCADE_RETURN_IF_ERROR(IntAttribute(file.get(), "width", in.width, path));
    SACCADE_RETURN_IF_ERROR(IntAttribute(file.get(), "height", in.height, path));
    const EventSpan& ev = in.events;
    // As DSEC's files: /events/t is relative to /t_offset, here the first event's
    // whole millisecond, so that a recording on an absolute clock (a Unix-time
    // AEDAT4, say) does not need a ms_to_idx from 1970 on.
    const size_t n = ev.size();
    const int64_t t_offset = n > 0 && ev.front().t_us >= 0 ? ev.front().t_us / 1000 * 1000 : 0;
    SACCADE_RETURN_IF_ERROR(WriteEvents(file.get(), ev, t_offset, z, path, progress));
    // DSEC's ms_to_idx: ms_to_idx[ms] is the first event with t - t_offset >= ms * 1000.
    std::vector<uint64_t> ms;
    if (n > 0 && ev.front().t_us >= 0) {
      const int64_t last_ms = (ev.back().t_us - t_offset) / 1000;
      ms.resize(static_cast<size_t>(last_ms) + 1);
      size_t i = 0;
      for (int64_t k = 0; k <= last_ms; ++k) {
        while (i < n && ev[i].t_us - t_offset < k * 1000) ++i;
        ms[static_cast<size_t>(k)] = i;
      }
    }
    SACCADE_RETURN_IF_ERROR(WriteDataset(file.get(), "/ms_to_idx", H5T_NATIVE_UINT64, ms.data(), ms.size(), 1, z, path));
    const long long offset = t_offset;
    SACCADE_RETURN_IF_ERROR(WriteDataset(file.get(), "/t_offset", H5T_NATIVE_LLONG, &offset, 1, 1, "none", path));
    if (!in.triggers.empty()) {
      Handle tg(H5Gcreate2(file.get(), "/triggers", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      std::vector<int64_t> tt;
      std::vector<uint8_t> id, val;
      for (const auto& tr : in.triggers) {
        tt.push_back(tr.t_us);
        id.push_back(tr.id);
        val.push_back(tr.value);
      }
      SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "t", H5T_NATIVE_INT64, tt.data(), tt.size(), 1, z, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "id", H5T_NATIVE_UINT8, id.data(), id.size(), 1, z, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "value", H5T_NATIVE_UINT8, val.data(), val.size(), 1, z, path));
    }
    if (!in.imu.empty()) {
      Handle ig(H5Gcreate2(file.get(), "/imu", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      std::vector<int64_t> it;
      std::vector<float> gyro, accel, temp;
      for (const auto& s : in.imu) {
        it.push_back(s.t_us);
        gyro.insert(gyro.end(), s.gyro_rad_s, s.gyro_rad_s + 3);
        accel.insert(accel.end(), s.accel_m_s2, s.accel_m_s2 + 3);
        temp.push_back(s.temperature_c);
      }
      SACCADE_RETURN_IF_ERROR(WriteDataset(ig.get(), "t", H5T_NATIVE_INT64, it.data(), it.size(), 1, z, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(ig.get(), "gyro_rad_s", H5T_NATIVE_FLOAT, gyro.data(), it.size(), 3, z, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(ig.get(), "accel_m_s2", H5T_NATIVE_FLOAT, accel.data(), it.size(), 3, z, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(ig.get(), "temperature_c", H5T_NATIVE_FLOAT, temp.data(), it.size(), 1, z, path));
    }
    errno = 0;
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) return H5Fail(path, "flush");
  }
  if (options.sync) {
    const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    const bool synced = fd >= 0 && ::fsync(fd) == 0;
    if (fd >= 0) ::close(fd);
    if (!synced) return Status::IoError("flushing " + tmp + ": " + std::strerror(errno));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    return Status::IoError("cannot move " + tmp + " to " + path + ": " + std::strerror(errno));
  cleanup.keep = true;
  return Status::Ok();
}

}  // namespace saccade::io
