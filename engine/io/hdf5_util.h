// Small RAII helpers over the HDF5 C API, shared by the HDF5 reader and writer.
#pragma once

#include <hdf5.h>

#include <string>
#include <utility>
#include <vector>

#include "engine/core/status.h"

namespace saccade::io::h5 {

// Owns one HDF5 identifier and closes it with the right function.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();
  // Gives the identifier up to the caller, who closes it (and sees the result).
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// Turns off HDF5's own printing of error stacks and registers the built-in LZF
// filter (once per process). Call before opening HDF5 files.
void SilenceErrors();

// Whether filter `id` can be used, loading its plugin if need be. A plugin it
// loads stays loaded for the life of the process: HDF5 unloads its plugins when
// the library closes at exit, and Blosc's keeps buffers for the process's life
// that would then be left unreachable (reported as leaks by LeakSanitizer).
bool FilterAvailable(H5Z_filter_t id);

bool Exists(hid_t loc, const std::string& path);
// Number of elements along the first dimension (-1 on error).
long long Length(hid_t dataset);
// Reads attribute `name` of `obj` as int64 / string, if present.
bool ReadIntAttribute(hid_t obj, const char* name, long long* value);

// The filters a dataset needs that this HDF5 cannot load, as a user message that
// names the Debian package (or says none exists, for Prophesee's ECF). Empty if fine.
// Empty, or why the dataset's storage cannot hold its declared elements (a compact
// or contiguous dataset whose stored bytes are fewer than elements x type size;
// libhdf5 would read past its buffer on such files instead of failing).
std::string StorageMismatch(hid_t dataset, const std::string& name);

// Number of elements of the dataset's dataspace (-1 if it has none).
long long Elements(hid_t dataset);

std::string MissingFilters(hid_t dataset, const std::string& dataset_name);

}  // namespace saccade::io::h5
