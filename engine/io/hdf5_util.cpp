#include "engine/io/hdf5_util.h"

#include <dlfcn.h>
#include <lzf.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

namespace saccade::io::h5 {

void Handle::reset() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: break;
  }
  id_ = H5I_INVALID_HID;
}

namespace {

// The LZF filter (id 32000) in the format h5py writes, so M3ED files read without
// a plugin. Debian 12's packaged LZF plugin does not load into a program that
// does not itself link liblzf; registering the codec here sidesteps that.
// cd_values[2], when present, is the uncompressed chunk size.
size_t LzfFilter(unsigned flags, size_t cd_nelmts, const unsigned cd_values[], size_t nbytes, size_t* buf_size,
                 void** buf) {
  if (flags & H5Z_FLAG_REVERSE) {
    size_t out_size = (cd_nelmts >= 3 && cd_values[2] != 0) ? cd_values[2] : *buf_size * 4;
    for (int attempt = 0; attempt < 8; ++attempt) {
      void* out = std::malloc(out_size);
      if (!out) return 0;
      const unsigned n = lzf_decompress(*buf, static_cast<unsigned>(nbytes), out, static_cast<unsigned>(out_size));
      if (n > 0) {
        std::free(*buf);
        *buf = out;
        *buf_size = out_size;
        return n;
      }
      std::free(out);
      if (errno != E2BIG) return 0;
      out_size *= 2;
    }
    return 0;
  }
  const size_t out_size = nbytes;  // no gain: fail, and HDF5 stores the chunk raw (optional filter)
  void* out = std::malloc(out_size);
  if (!out) return 0;
  const unsigned n = lzf_compress(*buf, static_cast<unsigned>(nbytes), out, static_cast<unsigned>(out_size));
  if (n == 0) {
    std::free(out);
    return 0;
  }
  std::free(*buf);
  *buf = out;
  *buf_size = out_size;
  return n;
}

void RegisterLzf() {
  static const H5Z_class2_t kLzf = {H5Z_CLASS_T_VERS, static_cast<H5Z_filter_t>(32000), 1, 1, "lzf", nullptr,
                                    nullptr, LzfFilter};
  H5Zregister(&kLzf);
}

}  // namespace

bool FilterAvailable(H5Z_filter_t id) {
  if (H5Zfilter_avail(id) <= 0) return false;
  // Mark every plugin library that is loaded as never to be unloaded
  // (RTLD_NOLOAD: nothing new is loaded; the handle taken here is given back).
  unsigned paths = 0;
  if (H5PLsize(&paths) < 0) return true;
  for (unsigned i = 0; i < paths; ++i) {
    char dir[4096];
    if (H5PLget(i, dir, sizeof dir) <= 0) continue;
    std::error_code ec;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() != ".so") continue;
      if (void* h = ::dlopen(it->path().c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE)) ::dlclose(h);
    }
  }
  return true;
}

void SilenceErrors() {
  static std::once_flag once;
  std::call_once(once, [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    RegisterLzf();
  });
}

bool Exists(hid_t loc, const std::string& path) {
  // Check each component so that a missing group does not raise an error.
  size_t pos = 0;
  while (true) {
    const size_t slash = path.find('/', pos + 1);
    const std::string part = path.substr(0, slash);
    if (!part.empty() && part != "/" && H5Lexists(loc, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) return true;
    pos = slash;
  }
}

long long Length(hid_t dataset) {
  Handle space(H5Dget_space(dataset));
  if (!space.valid()) return -1;
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1 || rank > 8) return rank == 0 ? 1 : -1;
  hsize_t dims[8];
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  return static_cast<long long>(dims[0]);
}

bool ReadIntAttribute(hid_t obj, const char* name, long long* value) {
  if (H5Aexists(obj, name) <= 0) return false;
  Handle a(H5Aopen(obj, name, H5P_DEFAULT));
  if (!a.valid()) return false;
  Handle space(H5Aget_space(a.get()));
  if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1) return false;  // one number, or none
  return H5Aread(a.get(), H5T_NATIVE_LLONG, value) >= 0;
}

long long Elements(hid_t dataset) {
  Handle space(H5Dget_space(dataset));
  if (!space.valid()) return -1;
  return static_cast<long long>(H5Sget_simple_extent_npoints(space.get()));
}

std::string StorageMismatch(hid_t dataset, const std::string& name) {
  Handle dcpl(H5Dget_create_plist(dataset));
  if (!dcpl.valid()) return "dataset " + name + " has no creation properties";
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout != H5D_COMPACT && layout != H5D_CONTIGUOUS) return "";
  Handle type(H5Dget_type(dataset));
  const long long n = Elements(dataset);
  const size_t elem = type.valid() ? H5Tget_size(type.get()) : 0;
  if (n < 0 || elem == 0) return "dataset " + name + " has no valid dataspace or type";
  const unsigned long long need = static_cast<unsigned long long>(n) * elem;
  const unsigned long long have = H5Dget_storage_size(dataset);
  // A contiguous dataset never written has no storage (it reads as the fill value).
  if ((layout == H5D_COMPACT || have != 0) && have < need)
    return "dataset " + name + " declares " + std::to_string(n) + " elements of " + std::to_string(elem) +
           " bytes but stores " + std::to_string(have) + " bytes";
  return "";
}

std::string MissingFilters(hid_t dataset, const std::string& name) {
  Handle dcpl(H5Dget_create_plist(dataset));
  if (!dcpl.valid()) return "";
  const int n = H5Pget_nfilters(dcpl.get());
  std::string missing;
  for (int i = 0; i < n; ++i) {
    unsigned flags = 0, cd[16];
    size_t ncd = 16;
    char fname[128] = {0};
    const H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &ncd, cd, sizeof(fname), fname, nullptr);
    if (id < 0 || FilterAvailable(id)) continue;
    std::string what;
    switch (id) {
      case 32001: what = "Blosc (filter 32001): install the Debian package hdf5-filter-plugin-blosc-serial"; break;
      case 32000: what = "LZF (filter 32000) is not registered"; break;
      case 32004: what = "LZ4 (filter 32004): install the Debian package hdf5-filter-plugin"; break;
      case 32008: what = "Bitshuffle (filter 32008): install the Debian package hdf5-filter-plugin"; break;
      case 36559:
        what = "ECF filter missing: Prophesee's ECF codec (filter 0x8ECF) is not packaged for Debian; export the "
               "recording as RAW (EVT 2/3) with Metavision, or install Prophesee's hdf5_ecf plugin";
        break;
      default: what = "filter " + std::to_string(id) + (fname[0] ? std::string(" (") + fname + ")" : "") + " is not available";
    }
    missing += (missing.empty() ? "" : "; ") + what;
  }
  if (missing.empty()) return "";
  return "dataset " + name + " needs a compression filter this system lacks: " + missing;
}

}  // namespace saccade::io::h5
