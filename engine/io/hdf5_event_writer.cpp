#include "engine/io/hdf5_event_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include "engine/core/ms_index.h"
#include "engine/io/hdf5_util.h"

namespace saccade::io {

namespace {

using h5::Handle;

constexpr hsize_t kZipChunk = hsize_t{1} << 20;  // events per chunk when compressed
constexpr hsize_t kRawChunk = hsize_t{1} << 16;  // events per chunk when not
constexpr size_t kRawSlab = size_t{1} << 21;     // events per positioned write of each column (32 chunks)
constexpr size_t kBlock = 4096;                  // O_DIRECT's unit of offsets, lengths and addresses
constexpr H5Z_filter_t kLz4Filter = 32004, kBloscFilter = 32001;

constexpr const char* kNames[4] = {"t", "x", "y", "p"};
constexpr size_t kElem[4] = {8, 2, 2, 1};
hid_t ColumnType(int c) {
  switch (c) {
    case 0: return H5T_NATIVE_INT64;
    case 1:
    case 2: return H5T_NATIVE_UINT16;
    default: return H5T_NATIVE_UINT8;
  }
}

// The system's reason for the last failure inside libhdf5, if it left one in errno
// (each step clears errno first, so it is not a stale one).
std::string SystemReason() { return errno != 0 ? std::string(": ") + std::strerror(errno) : std::string(); }

Status H5Fail(const std::string& path, const std::string& what) {
  return Status::IoError("writing HDF5 " + path + ": " + what + " failed" + SystemReason());
}

// The filters of `compression` on a dataset creation property list.
Status AddFilters(hid_t dcpl, const std::string& compression, size_t elem_bytes, const std::string& path) {
  if (compression == "gzip") {
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 1);
  } else if (compression == "lz4") {
    if (!h5::FilterAvailable(kLz4Filter))
      return Status::Unsupported(path + ": the HDF5 LZ4 filter plugin (32004) is not installed (Debian: hdf5-filter-plugin)");
    H5Pset_filter(dcpl, kLz4Filter, H5Z_FLAG_MANDATORY, 0, nullptr);
  } else if (compression == "zstd") {
    if (!h5::FilterAvailable(kBloscFilter))
      return Status::Unsupported(path + ": the HDF5 Blosc filter plugin (32001) is not installed "
                                 "(Debian: hdf5-filter-plugin-blosc-serial)");
    // Blosc's parameters: four it fills in itself, then level 5, byte shuffle, zstd (code 5).
    const unsigned cd[7] = {0, 0, static_cast<unsigned>(elem_bytes), 0, 5, 1, 5};
    H5Pset_filter(dcpl, kBloscFilter, H5Z_FLAG_MANDATORY, 7, cd);
  }
  return Status::Ok();
}

// The creation properties of a fixed `rows` x `cols` dataset (the side streams):
// contiguous without compression, one chunk of up to 2^20 rows with.
Result<Handle> CreationProperties(const std::string& compression, hsize_t rows, hsize_t cols, size_t elem_bytes,
                                  const std::string& path) {
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (compression == "none" || rows == 0) return dcpl;
  const hsize_t chunk[2] = {std::min(rows, kZipChunk), cols};
  H5Pset_chunk(dcpl.get(), cols > 1 ? 2 : 1, chunk);
  SACCADE_RETURN_IF_ERROR(AddFilters(dcpl.get(), compression, elem_bytes, path));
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

Status SideStreams(hid_t file, const Hdf5Extras& extras, const std::string& z, const std::string& path) {
  if (!extras.triggers.empty()) {
    Handle tg(H5Gcreate2(file, "/triggers", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    std::vector<int64_t> tt;
    std::vector<uint8_t> id, val;
    for (const auto& tr : extras.triggers) {
      tt.push_back(tr.t_us);
      id.push_back(tr.id);
      val.push_back(tr.value);
    }
    SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "t", H5T_NATIVE_INT64, tt.data(), tt.size(), 1, z, path));
    SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "id", H5T_NATIVE_UINT8, id.data(), id.size(), 1, z, path));
    SACCADE_RETURN_IF_ERROR(WriteDataset(tg.get(), "value", H5T_NATIVE_UINT8, val.data(), val.size(), 1, z, path));
  }
  if (!extras.imu.empty()) {
    Handle ig(H5Gcreate2(file, "/imu", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    std::vector<int64_t> it;
    std::vector<float> gyro, accel, temp;
    for (const auto& s : extras.imu) {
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
  return Status::Ok();
}

struct FreeAligned {
  void operator()(char* p) const { std::free(p); }
};

// One slab of the four columns, converted from events, and where its bytes go.
struct Slab {
  struct Run {
    int column;
    uint64_t at;  // file offset
    size_t from;  // byte in the column's buffer
    size_t bytes;
  };
  std::unique_ptr<char, FreeAligned> col[4];
  size_t n = 0;        // events held
  uint64_t first = 0;  // index of the first of them in the recording
  std::vector<Run> runs;
  explicit Slab(size_t capacity) {
    for (int c = 0; c < 4; ++c)
      col[c].reset(static_cast<char*>(std::aligned_alloc(kBlock, (capacity * kElem[c] + kBlock - 1) / kBlock * kBlock)));
  }
};

Status PwriteAll(int fd, const char* data, size_t n, uint64_t offset, const std::string& path) {
  while (n > 0) {
    const ssize_t k = ::pwrite(fd, data, n, static_cast<off_t>(offset));
    if (k < 0) {
      if (errno == EINTR) continue;
      return Status::IoError("writing " + path + ": " + std::strerror(errno));
    }
    data += k;
    n -= static_cast<size_t>(k);
    offset += static_cast<uint64_t>(k);
  }
  return Status::Ok();
}

// DSEC's time base and index, built as the events go by. /events/t is relative
// to t_offset, the first event's whole millisecond, so that a recording on an
// absolute clock (a Unix-time AEDAT4, say) does not need a ms_to_idx from 1970
// on. ms_to_idx[ms] is the first event with t - t_offset >= ms * 1000 (empty
// for negative times): the per-millisecond index every event buffer keeps
// (MsIndexBuilder), whose base is that same whole millisecond.
struct Hdf5TimeIndex {
  uint64_t events = 0;
  int64_t t_offset = 0;
  // Takes the next time-sorted events into the count, t_offset and ms_to_idx.
  Status add_events(const Event* e, size_t n);
  const std::vector<uint64_t>& ms_to_idx() const { return ms_.bins(); }

 private:
  bool indexed_ = false;
  MsIndexBuilder ms_;
};

Status Hdf5TimeIndex::add_events(const Event* e, size_t n) {
  if (n == 0) return Status::Ok();
  if (events == 0) {
    indexed_ = e[0].t_us >= 0;
    t_offset = indexed_ ? e[0].t_us / 1000 * 1000 : 0;  // the index's own base, floor(t_first / 1000) * 1000
  }
  for (size_t i = 0; indexed_ && i < n; ++i)
    if (!ms_.add(e[i].t_us, events + i)) return MsIndexBuilder::SpanTooLong(events + i, e[i].t_us, ms_.first_t_us());
  events += n;
  return Status::Ok();
}

}  // namespace

struct Hdf5EventWriter::State {
  std::string file, path, compression;
  hsize_t chunk = kRawChunk;  // events per chunk of each column
  size_t capacity = kRawSlab; // events per slab
  Handle h5;                  // the file
  Handle cols[4];             // the event columns
  Hdf5TimeIndex index;
  std::vector<Slab> slabs;
  int filling = 0;

  // Uncompressed: each slab's bytes are written at its chunks' addresses, on the thread.
  bool raw = false;
  int fd = -1;         // buffered: tails, and everything where O_DIRECT is refused
  int direct_fd = -1;  // O_DIRECT, or -1
  std::thread thread;
  std::mutex m;
  std::condition_variable cv;
  std::deque<int> queue;          // slabs handed to the thread, in order
  bool busy[2] = {false, false};  // a slab queued or being written
  bool stop = false;
  Status error;

  ~State() {
    if (thread.joinable()) {
      {
        std::lock_guard<std::mutex> lock(m);
        stop = true;
      }
      cv.notify_all();
      thread.join();
    }
    if (fd >= 0) ::close(fd);
    if (direct_fd >= 0) ::close(direct_fd);
  }

  Status WriteRuns(const Slab& s) {
    for (const Slab::Run& r : s.runs) {
      const char* data = s.col[r.column].get() + r.from;
      size_t whole = 0;
      if (direct_fd >= 0 && r.at % kBlock == 0) {
        whole = r.bytes / kBlock * kBlock;
        if (whole > 0 && !PwriteAll(direct_fd, data, whole, r.at, path).ok()) {
          // A file system that takes O_DIRECT at open but not at write: the
          // buffered descriptor writes it all (and reports a real failure).
          ::close(direct_fd);
          direct_fd = -1;
          whole = 0;
        }
      }
      SACCADE_RETURN_IF_ERROR(PwriteAll(fd, data + whole, r.bytes - whole, r.at + whole, path));
    }
    return Status::Ok();
  }

  void WriterLoop() {
    std::unique_lock<std::mutex> lock(m);
    for (;;) {
      cv.wait(lock, [this] { return stop || !queue.empty(); });
      if (stop) return;
      const int k = queue.front();
      queue.pop_front();
      const bool failed = !error.ok();
      lock.unlock();
      const Status st = failed ? Status::Ok() : WriteRuns(slabs[k]);
      lock.lock();
      if (!st.ok() && error.ok()) error = st;
      busy[k] = false;
      cv.notify_all();
    }
  }

  // Grows the columns to hold slab `s` and lists where its bytes go; *placed is
  // false when some chunk of it has no address (then libhdf5 writes the slab).
  Status Grow(Slab* s, bool* placed) {
    const hsize_t extent = s->first + s->n;
    s->runs.clear();
    *placed = raw;
    for (int c = 0; c < 4; ++c) {
      errno = 0;
      if (H5Dset_extent(cols[c].get(), &extent) < 0)
        return H5Fail(path, std::string("growing dataset /events/") + kNames[c]);
      for (hsize_t j = s->first; *placed && j < extent; j += chunk) {
        haddr_t at = HADDR_UNDEF;
        hsize_t stored = 0;
        if (H5Dget_chunk_info_by_coord(cols[c].get(), &j, nullptr, &at, &stored) < 0 || at == HADDR_UNDEF) {
          *placed = false;
          break;
        }
        const size_t from = static_cast<size_t>(j - s->first) * kElem[c];
        const size_t bytes = static_cast<size_t>(std::min<hsize_t>(chunk, extent - j)) * kElem[c];
        if (!s->runs.empty() && s->runs.back().column == c && s->runs.back().at + s->runs.back().bytes == at &&
            s->runs.back().from + s->runs.back().bytes == from)
          s->runs.back().bytes += bytes;  // the next chunk lies right after: one write
        else
          s->runs.push_back({c, static_cast<uint64_t>(at), from, bytes});
      }
    }
    return Status::Ok();
  }

  // Writes slab `s` through libhdf5 (compressed, or a chunk without an address).
  Status WriteThroughLibrary(const Slab& s) {
    errno = 0;
    const hsize_t at = s.first, k = s.n;
    Handle mem(H5Screate_simple(1, &k, nullptr));
    for (int c = 0; c < 4; ++c) {
      Handle space(H5Dget_space(cols[c].get()));
      H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, &at, nullptr, &k, nullptr);
      if (H5Dwrite(cols[c].get(), ColumnType(c), mem.get(), space.get(), H5P_DEFAULT, s.col[c].get()) < 0)
        return H5Fail(path, std::string("writing dataset /events/") + kNames[c]);
    }
    return Status::Ok();
  }

  // Hands the filled slab on and makes the other one the next to fill.
  Status Submit() {
    Slab& s = slabs[filling];
    if (s.n == 0) return Status::Ok();
    const uint64_t next = s.first + s.n;
    bool placed = false;
    SACCADE_RETURN_IF_ERROR(Grow(&s, &placed));
    if (!placed) {
      SACCADE_RETURN_IF_ERROR(WriteThroughLibrary(s));
      s.first = next;
      s.n = 0;
      return Status::Ok();
    }
    std::unique_lock<std::mutex> lock(m);
    if (!error.ok()) return error;
    busy[filling] = true;
    queue.push_back(filling);
    cv.notify_all();
    filling = 1 - filling;
    cv.wait(lock, [this] { return !busy[filling]; });
    if (!error.ok()) return error;
    slabs[filling].first = next;
    slabs[filling].n = 0;
    return Status::Ok();
  }

  Status Drain() {
    if (!thread.joinable()) return Status::Ok();
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [this] { return queue.empty() && !busy[0] && !busy[1]; });
    return error;
  }
};

Hdf5EventWriter::Hdf5EventWriter(std::string file, std::string path, std::string compression, uint64_t expected_events)
    : s_(std::make_unique<State>()) {
  State& s = *s_;
  s.file = std::move(file);
  s.path = std::move(path);
  s.compression = std::move(compression);
  s.raw = s.compression == "none";
  const hsize_t most = s.raw ? kRawChunk : kZipChunk;
  s.chunk = expected_events > 0 ? std::min<hsize_t>(expected_events, most) : most;
  // A slab is whole chunks, so that the next slab's first chunk starts on a boundary.
  if (!s.raw)
    s.capacity = static_cast<size_t>(s.chunk);
  else if (expected_events == 0)
    s.capacity = kRawSlab;
  else
    s.capacity = static_cast<size_t>((std::min<hsize_t>(kRawSlab, expected_events) + s.chunk - 1) / s.chunk * s.chunk);
}

Hdf5EventWriter::~Hdf5EventWriter() = default;

uint64_t Hdf5EventWriter::events() const { return s_->index.events; }

bool Hdf5EventWriter::wrote_direct() const { return s_->raw && s_->direct_fd >= 0; }

Status Hdf5EventWriter::create() {
  State& s = *s_;
  const std::string& path = s.path;
  h5::SilenceErrors();
  errno = 0;
  // Objects of 4 KiB and more start on a 4 KiB boundary: the columns' chunks can
  // then be written with O_DIRECT.
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_alignment(fapl.get(), kBlock, kBlock);
  s.h5 = Handle(H5Fcreate(s.file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
  if (!s.h5.valid()) return Status::IoError("cannot create HDF5 file " + s.file + SystemReason());
  Handle g(H5Gcreate2(s.h5.get(), "/events", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!g.valid()) return H5Fail(path, "group /events");
  const hsize_t none = 0, unlimited = H5S_UNLIMITED;
  Handle space(H5Screate_simple(1, &none, &unlimited));
  for (int c = 0; c < 4; ++c) {
    errno = 0;
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 1, &s.chunk);
    if (s.raw) {
      // Chunks get their place in the file as the dataset grows, and are never filled.
      H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY);
      H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER);
    } else {
      SACCADE_RETURN_IF_ERROR(AddFilters(dcpl.get(), s.compression, kElem[c], path));
    }
    s.cols[c] = Handle(H5Dcreate2(g.get(), kNames[c], ColumnType(c), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    if (!s.cols[c].valid()) return H5Fail(path, std::string("creating dataset /events/") + kNames[c]);
  }
  s.slabs.emplace_back(s.capacity);
  if (!s.raw) return Status::Ok();
  s.slabs.emplace_back(s.capacity);
  s.fd = ::open(s.file.c_str(), O_WRONLY | O_CLOEXEC);
  if (s.fd < 0) return Status::IoError("cannot open " + s.file + ": " + std::strerror(errno));
  s.direct_fd = ::open(s.file.c_str(), O_WRONLY | O_CLOEXEC | O_DIRECT);  // -1 where refused
  s.thread = std::thread([this] { s_->WriterLoop(); });
  return Status::Ok();
}

Status Hdf5EventWriter::append(const Event* e, size_t n) {
  State& s = *s_;
  if (s.slabs.empty()) return Status::Failure("writing " + s.path + ": events appended before the file was created");
  SACCADE_RETURN_IF_ERROR(s.index.add_events(e, n));
  const int64_t t_offset = s.index.t_offset;
  while (n > 0) {
    Slab& slab = s.slabs[s.filling];
    const size_t take = std::min(n, s.capacity - slab.n);
    auto* t = reinterpret_cast<int64_t*>(slab.col[0].get()) + slab.n;
    auto* x = reinterpret_cast<uint16_t*>(slab.col[1].get()) + slab.n;
    auto* y = reinterpret_cast<uint16_t*>(slab.col[2].get()) + slab.n;
    auto* p = reinterpret_cast<uint8_t*>(slab.col[3].get()) + slab.n;
    for (size_t i = 0; i < take; ++i) {
      t[i] = e[i].t_us - t_offset;
      x[i] = e[i].x;
      y[i] = e[i].y;
      p[i] = e[i].polarity ? 1 : 0;
    }
    slab.n += take;
    e += take;
    n -= take;
    if (slab.n == s.capacity) SACCADE_RETURN_IF_ERROR(s.Submit());
  }
  return Status::Ok();
}

Status Hdf5EventWriter::finish(const Hdf5Extras& extras) {
  State& s = *s_;
  if (s.slabs.empty()) return Status::Failure("writing " + s.path + ": finished before the file was created");
  SACCADE_RETURN_IF_ERROR(s.Submit());
  SACCADE_RETURN_IF_ERROR(s.Drain());
  const hid_t file = s.h5.get();
  const std::string& z = s.compression;
  SACCADE_RETURN_IF_ERROR(IntAttribute(file, "saccade_version", 1, s.path));
  SACCADE_RETURN_IF_ERROR(IntAttribute(file, "width", extras.width, s.path));
  SACCADE_RETURN_IF_ERROR(IntAttribute(file, "height", extras.height, s.path));
  const auto& ms = s.index.ms_to_idx();
  SACCADE_RETURN_IF_ERROR(WriteDataset(file, "/ms_to_idx", H5T_NATIVE_UINT64, ms.data(), ms.size(), 1, z, s.path));
  const long long offset = s.index.t_offset;
  SACCADE_RETURN_IF_ERROR(WriteDataset(file, "/t_offset", H5T_NATIVE_LLONG, &offset, 1, 1, "none", s.path));
  SACCADE_RETURN_IF_ERROR(SideStreams(file, extras, z, s.path));
  for (auto& c : s.cols) c.reset();
  errno = 0;
  if (H5Fclose(s.h5.release()) < 0) return H5Fail(s.path, "closing");
  if (s.fd >= 0) {
    const int fd = s.fd;
    s.fd = -1;
    if (::close(fd) != 0) return Status::IoError("closing " + s.file + ": " + std::strerror(errno));
  }
  return Status::Ok();
}

}  // namespace saccade::io
