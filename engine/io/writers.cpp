#include "engine/io/writers.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>

#include "engine/core/atomic_file.h"
#include "engine/io/hdf5_util.h"
#include "engine/io/raw_header.h"
#include "engine/io/reader.h"

namespace saccade::io {

namespace {

bool Report(const Progress& p, size_t i, size_t n, const char* stage) {
  return p.report(n ? static_cast<double>(i) / n : 1.0, stage);
}

}  // namespace

WriteInput SliceForWriting(const Recording& rec, int64_t t0, int64_t t1) {
  WriteInput in;
  in.events = rec.events.slice(t0, t1);
  for (const auto& t : rec.triggers)
    if (t.t_us >= t0 && t.t_us < t1) in.triggers.push_back(t);
  for (const auto& s : rec.imu)
    if (s.t_us >= t0 && s.t_us < t1) in.imu.push_back(s);
  in.width = rec.info.width;
  in.height = rec.info.height;
  in.metadata = rec.info.metadata;
  return in;
}

Status WriteCsv(const std::string& path, const WriteInput& in, const Progress& progress) {
  AtomicFile f(path);
  SACCADE_RETURN_IF_ERROR(f.open());
  SACCADE_RETURN_IF_ERROR(f.write(std::string("t,x,y,p\n")));
  std::vector<char> line(1 << 16);
  size_t used = 0;
  const EventSpan& ev = in.events;
  for (size_t i = 0; i < ev.size(); ++i) {
    if (line.size() - used < 64) {
      SACCADE_RETURN_IF_ERROR(f.write(line.data(), used));
      used = 0;
      if ((i & 0xFFFFF) == 0 && !Report(progress, i, ev.size(), "writing CSV")) return Status::Cancelled("writing cancelled");
    }
    char* p = line.data() + used;
    char* end = line.data() + line.size();
    p = std::to_chars(p, end, ev[i].t_us).ptr;
    *p++ = ',';
    p = std::to_chars(p, end, ev[i].x).ptr;
    *p++ = ',';
    p = std::to_chars(p, end, ev[i].y).ptr;
    *p++ = ',';
    *p++ = ev[i].polarity ? '1' : '0';
    *p++ = '\n';
    used = static_cast<size_t>(p - line.data());
  }
  SACCADE_RETURN_IF_ERROR(f.write(line.data(), used));
  return f.commit();
}

Status WriteEvt2(const std::string& path, const WriteInput& in, const Progress& progress) {
  const EventSpan& ev = in.events;
  if (!ev.empty() && ev.front().t_us < 0)
    return Status::InvalidArgument("EVT 2.0 cannot hold negative timestamps (first event at t=" +
                                   std::to_string(ev.front().t_us) + " us)");
  if (in.width > 2048 || in.height > 2048)
    return Status::InvalidArgument("EVT 2.0 holds coordinates up to 2047; the sensor is " + std::to_string(in.width) +
                                   "x" + std::to_string(in.height));
  AtomicFile f(path);
  SACCADE_RETURN_IF_ERROR(f.open());
  std::map<std::string, std::string> keys;
  for (const char* k : {"serial_number", "plugin_name", "system_ID", "date", "Date", "integrator_name"})
    if (auto it = in.metadata.find(k); it != in.metadata.end()) keys[k] = it->second;
  keys["evt"] = "2.0";
  keys["format"] = "EVT2;height=" + std::to_string(in.height) + ";width=" + std::to_string(in.width);
  keys["geometry"] = std::to_string(in.width) + "x" + std::to_string(in.height);
  keys["generator"] = "saccade";
  SACCADE_RETURN_IF_ERROR(f.write(FormatRawHeader(keys)));

  std::vector<uint32_t> words;
  words.reserve(1 << 16);
  int64_t current_high = -1;
  const auto time_high = [&](int64_t t) {
    const int64_t high = t >> 6;
    if (high != current_high) {
      words.push_back((0x8u << 28) | static_cast<uint32_t>(high & 0x0FFFFFFF));
      current_high = high;
    }
  };
  size_t ti = 0;
  for (size_t i = 0; i <= ev.size(); ++i) {
    // Triggers go in time order between the events.
    while (ti < in.triggers.size() && (i == ev.size() || in.triggers[ti].t_us <= ev[i].t_us)) {
      const Trigger& tr = in.triggers[ti++];
      if (tr.t_us < 0) continue;
      time_high(tr.t_us);
      words.push_back((0xAu << 28) | static_cast<uint32_t>(tr.t_us & 0x3F) << 22 |
                      static_cast<uint32_t>(tr.id & 0x1F) << 8 | (tr.value & 1u));
    }
    if (i == ev.size()) break;
    const Event& e = ev[i];
    time_high(e.t_us);
    words.push_back(static_cast<uint32_t>(e.polarity ? 1 : 0) << 28 | static_cast<uint32_t>(e.t_us & 0x3F) << 22 |
                    static_cast<uint32_t>(e.x & 0x7FF) << 11 | static_cast<uint32_t>(e.y & 0x7FF));
    if (words.size() >= (1 << 16) - 8) {
      SACCADE_RETURN_IF_ERROR(f.write(words.data(), words.size() * 4));
      words.clear();
      if (!Report(progress, i, ev.size(), "writing EVT2")) return Status::Cancelled("writing cancelled");
    }
  }
  SACCADE_RETURN_IF_ERROR(f.write(words.data(), words.size() * 4));
  return f.commit();
}

namespace {

using h5::Handle;

// The system's reason for the last failure inside libhdf5, if it left one in errno
// (writers clear errno before each step, so it is not a stale one).
std::string SystemReason() { return errno != 0 ? std::string(": ") + std::strerror(errno) : std::string(); }

Status H5Fail(const std::string& path, const std::string& what) {
  return Status::IoError("writing HDF5 " + path + ": " + what + " failed" + SystemReason());
}

// One chunked, shuffled, deflated 1-D (or N x cols) dataset written in one go.
template <class T>
Status WriteDataset(hid_t loc, const char* name, hid_t type, const T* data, hsize_t rows, hsize_t cols,
                    const std::string& path) {
  errno = 0;
  const int rank = cols > 1 ? 2 : 1;
  const hsize_t dims[2] = {rows, cols};
  Handle space(H5Screate_simple(rank, dims, nullptr));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (rows > 0) {
    const hsize_t chunk[2] = {std::min<hsize_t>(rows, 1 << 16), cols};
    H5Pset_chunk(dcpl.get(), rank, chunk);
    H5Pset_shuffle(dcpl.get());
    H5Pset_deflate(dcpl.get(), 1);
  }
  Handle ds(H5Dcreate2(loc, name, type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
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

}  // namespace

Status WriteHdf5(const std::string& path, const WriteInput& in, const Progress& progress) {
  h5::SilenceErrors();
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  struct Cleanup {
    std::string p;
    bool keep = false;
    ~Cleanup() {
      if (!keep) ::unlink(p.c_str());
    }
  } cleanup{tmp};
  {
    errno = 0;
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    if (!file.valid()) return Status::IoError("cannot create HDF5 file " + tmp + SystemReason());
    SACCADE_RETURN_IF_ERROR(IntAttribute(file.get(), "saccade_version", 1, path));
    SACCADE_RETURN_IF_ERROR(IntAttribute(file.get(), "width", in.width, path));
    SACCADE_RETURN_IF_ERROR(IntAttribute(file.get(), "height", in.height, path));
    const EventSpan& ev = in.events;
    const size_t n = ev.size();
    std::vector<int64_t> t(n);
    std::vector<uint16_t> x(n), y(n);
    std::vector<uint8_t> p(n);
    for (size_t i = 0; i < n; ++i) {
      t[i] = ev[i].t_us;
      x[i] = ev[i].x;
      y[i] = ev[i].y;
      p[i] = ev[i].polarity ? 1 : 0;
    }
    if (!progress.report(0.2, "writing HDF5")) return Status::Cancelled("writing cancelled");
    Handle g(H5Gcreate2(file.get(), "/events", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    if (!g.valid()) return H5Fail(path, "group /events");
    SACCADE_RETURN_IF_ERROR(WriteDataset(g.get(), "t", H5T_NATIVE_INT64, t.data(), n, 1, path));
    SACCADE_RETURN_IF_ERROR(WriteDataset(g.get(), "x", H5T_NATIVE_UINT16, x.data(), n, 1, path));
    SACCADE_RETURN_IF_ERROR(WriteDataset(g.get(), "y", H5T_NATIVE_UINT16, y.data(), n, 1, path));
    SACCADE_RETURN_IF_ERROR(WriteDataset(g.get(), "p", H5T_NATIVE_UINT8, p.data(), n, 1, path));
    // DSEC's ms_to_idx: ms_to_idx[ms] is the first event with t >= ms * 1000 (t relative to t_offset = 0).
    std::vector<uint64_t> ms;
    if (n > 0 && t.front() >= 0) {
      const int64_t last_ms = t.back() / 1000;
      ms.resize(static_cast<size_t>(last_ms) + 1);
      size_t i = 0;
      for (int64_t k = 0; k <= last_ms; ++k) {
        while (i < n && t[i] < k * 1000) ++i;
        ms[static_cast<size_t>(k)] = i;
      }
    }
    SACCADE_RETURN_IF_ERROR(WriteDataset(file.get(), "/ms_to_idx", H5T_NATIVE_UINT64, ms.data(), ms.size(), 1, path));
    const long long zero = 0;
    SACCADE_RETURN_IF_ERROR(WriteDataset(file.get(), "/t_offset", H5T_NATIVE_LLONG, &zero, 1, 1, path));
    if (!progress.report(0.8, "writing HDF5")) return Status::Cancelled("writing cancelled");
    if (!in.triggers.empty()) {
      Handle tg(H5Gcreate2(file.get(), "/triggers", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      std::vector<int64_t> tt;
      std::vector<uint8_t> id, val;
      for (const auto& tr : in.triggers) {
        tt.push_back(tr.t_us);
        id.push_back(tr.id);
        val.push_back(tr.value);
      }
      SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "t", H5T_NATIVE_INT64, tt.data(), tt.size(), 1, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "id", H5T_NATIVE_UINT8, id.data(), id.size(), 1, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "value", H5T_NATIVE_UINT8, val.data(), val.size(), 1, path));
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
      SACCADE_RETURN_IF_ERROR(WriteDataset(ig.get(), "t", H5T_NATIVE_INT64, it.data(), it.size(), 1, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(ig.get(), "gyro_rad_s", H5T_NATIVE_FLOAT, gyro.data(), it.size(), 3, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(ig.get(), "accel_m_s2", H5T_NATIVE_FLOAT, accel.data(), it.size(), 3, path));
      SACCADE_RETURN_IF_ERROR(WriteDataset(ig.get(), "temperature_c", H5T_NATIVE_FLOAT, temp.data(), it.size(), 1, path));
    }
    errno = 0;
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) return H5Fail(path, "flush");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    return Status::IoError("cannot move " + tmp + " to " + path + ": " + std::strerror(errno));
  cleanup.keep = true;
  return Status::Ok();
}

Status WriteByExtension(const std::string& path, const WriteInput& in, const Progress& progress) {
  const std::string ext = LowerExtension(path);
  if (ext == ".csv" || ext == ".txt") return WriteCsv(path, in, progress);
  if (ext == ".h5" || ext == ".hdf5") return WriteHdf5(path, in, progress);
  if (ext == ".raw") return WriteEvt2(path, in, progress);
  return Status::InvalidArgument("cannot choose a writer for '" + path + "': use .csv, .txt, .h5, .hdf5 or .raw");
}

}  // namespace saccade::io
