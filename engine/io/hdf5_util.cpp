#include "engine/io/hdf5_util.h"

#include <H5Zpublic.h>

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

void SilenceErrors() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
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
  return H5Aread(a.get(), H5T_NATIVE_LLONG, value) >= 0;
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
    if (id < 0 || H5Zfilter_avail(id) > 0) continue;
    std::string what;
    switch (id) {
      case 32001: what = "Blosc (filter 32001): install the Debian package hdf5-filter-plugin-blosc-serial"; break;
      case 32000: what = "LZF (filter 32000): install the Debian package hdf5-plugin-lzf"; break;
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
