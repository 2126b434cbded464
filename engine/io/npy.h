// NumPy .npy container: header parsing and typed field access, for event arrays
// and the Gen1 / 1Mpx box files. Fields are found by name, never by offset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/status.h"

namespace saccade::io {

enum class NpyType { kBool, kI1, kI2, kI4, kI8, kU1, kU2, kU4, kU8, kF4, kF8, kPad };

struct NpyField {
  std::string name;
  NpyType type = NpyType::kPad;
  size_t offset = 0;  // bytes from the start of a record
  size_t size = 0;
};

struct NpyHeader {
  size_t data_offset = 0;      // first byte of the array data
  size_t record_bytes = 0;     // itemsize
  uint64_t rows = 0;           // shape[0]
  uint64_t cols = 1;           // shape[1] for plain 2-D arrays, 1 for 1-D / structured
  bool structured = false;     // descr is a list of fields
  std::vector<NpyField> fields;  // one unnamed field for plain arrays
  const NpyField* find(const std::vector<std::string>& names) const;
};

// Parses and validates the header of an .npy file held in [data, data + size):
// magic, version 1/2/3, little-endian types only, C order, data fitting the file.
Result<NpyHeader> ParseNpyHeader(const uint8_t* data, size_t size);

// Reads one value of `type` at p as double / int64 (a float read as int64
// saturates; NaN reads 0).
double NpyReadDouble(const uint8_t* p, NpyType type);
int64_t NpyReadInt(const uint8_t* p, NpyType type);
bool NpyIsFloat(NpyType type);

// Writes an .npy header (version 1.0) for a structured array of `rows` records.
std::string FormatNpyHeader(const std::vector<std::pair<std::string, std::string>>& descr, uint64_t rows);

}  // namespace saccade::io
