#include "engine/io/npy.h"

#include <cstring>
#include <limits>
#include <string_view>

namespace saccade::io {

namespace {

bool TypeOf(const std::string& s, NpyType* t, size_t* size, std::string* err) {
  if (s.size() < 3) {
    *err = "dtype '" + s + "' is not understood";
    return false;
  }
  const char order = s[0];
  const std::string code = s.substr(1);
  if (order == '>' && code != "u1" && code != "i1" && code != "b1") {
    *err = "big-endian dtype '" + s + "' is not supported (convert with arr.astype(arr.dtype.newbyteorder('<')))";
    return false;
  }
  if (order != '<' && order != '|' && order != '=' && order != '>') {
    *err = "dtype '" + s + "' is not understood";
    return false;
  }
  static const struct {
    const char* code;
    NpyType type;
    size_t size;
  } kTypes[] = {{"b1", NpyType::kBool, 1}, {"i1", NpyType::kI1, 1}, {"i2", NpyType::kI2, 2},
                {"i4", NpyType::kI4, 4},   {"i8", NpyType::kI8, 8}, {"u1", NpyType::kU1, 1},
                {"u2", NpyType::kU2, 2},   {"u4", NpyType::kU4, 4}, {"u8", NpyType::kU8, 8},
                {"f4", NpyType::kF4, 4},   {"f8", NpyType::kF8, 8}};
  for (const auto& k : kTypes) {
    if (code == k.code) {
      *t = k.type;
      *size = k.size;
      return true;
    }
  }
  if (code[0] == 'V') {
    *t = NpyType::kPad;
    *size = static_cast<size_t>(std::atoi(code.c_str() + 1));
    return *size > 0;
  }
  *err = "dtype '" + s + "' is not supported";
  return false;
}

// Minimal reader of the Python literal in the header: quoted strings, tuples,
// lists, numbers, True/False.
class Lit {
 public:
  explicit Lit(std::string_view s) : s_(s) {}
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t')) ++i_;
  }
  bool eat(char c) {
    ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool str(std::string* out) {
    ws();
    if (i_ >= s_.size() || (s_[i_] != '\'' && s_[i_] != '"')) return false;
    const char q = s_[i_++];
    const size_t b = i_;
    while (i_ < s_.size() && s_[i_] != q) ++i_;
    if (i_ >= s_.size()) return false;
    *out = std::string(s_.substr(b, i_ - b));
    ++i_;
    return true;
  }
  bool integer(uint64_t* v) {
    ws();
    const size_t b = i_;
    *v = 0;
    while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') *v = *v * 10 + static_cast<uint64_t>(s_[i_++] - '0');
    if (i_ < s_.size() && s_[i_] == 'L') ++i_;
    return i_ > b;
  }
  bool word(const char* w) {
    ws();
    const size_t n = std::strlen(w);
    if (s_.compare(i_, n, w) == 0) {
      i_ += n;
      return true;
    }
    return false;
  }
  size_t pos() const { return i_; }

 private:
  std::string_view s_;
  size_t i_ = 0;
};

}  // namespace

const NpyField* NpyHeader::find(const std::vector<std::string>& names) const {
  for (const auto& n : names)
    for (const auto& f : fields)
      if (f.name == n && f.type != NpyType::kPad) return &f;
  return nullptr;
}

Result<NpyHeader> ParseNpyHeader(const uint8_t* data, size_t size) {
  if (size < 10 || std::memcmp(data, "\x93NUMPY", 6) != 0) return Status::BadInput("byte 0: not an .npy file (no \\x93NUMPY magic)");
  const uint8_t major = data[6];
  size_t header_len = 0, pre = 0;
  if (major == 1) {
    header_len = data[8] | (data[9] << 8);
    pre = 10;
  } else if (major == 2 || major == 3) {
    if (size < 12) return Status::BadInput("byte 8: .npy header length is truncated");
    header_len = static_cast<size_t>(data[8]) | (static_cast<size_t>(data[9]) << 8) |
                 (static_cast<size_t>(data[10]) << 16) | (static_cast<size_t>(data[11]) << 24);
    pre = 12;
  } else {
    return Status::BadInput("byte 6: .npy version " + std::to_string(major) + " is not 1, 2 or 3");
  }
  if (header_len > size - pre) return Status::BadInput("byte 8: .npy header length " + std::to_string(header_len) +
                                                       " runs past the end of the file");
  const std::string_view text(reinterpret_cast<const char*>(data) + pre, header_len);
  NpyHeader h;
  h.data_offset = pre + header_len;
  const auto bad = [&](const std::string& why) { return Status::BadInput(".npy header: " + why + ": " + std::string(text.substr(0, 200))); };

  Lit lit(text);
  if (!lit.eat('{')) return bad("expected a dict");
  bool have_descr = false, have_shape = false, fortran = false;
  std::vector<uint64_t> shape;
  while (!lit.eat('}')) {
    std::string key;
    if (!lit.str(&key) || !lit.eat(':')) return bad("expected 'key':");
    if (key == "descr") {
      have_descr = true;
      std::string s, err;
      if (lit.str(&s)) {
        NpyField f;
        if (!TypeOf(s, &f.type, &f.size, &err)) return bad(err);
        h.fields.push_back(f);
        h.record_bytes = f.size;
      } else if (lit.eat('[')) {
        h.structured = true;
        size_t off = 0;
        while (!lit.eat(']')) {
          NpyField f;
          std::string type;
          if (!lit.eat('(') || !lit.str(&f.name) || !lit.eat(',') || !lit.str(&type)) return bad("expected ('name', 'type')");
          if (lit.eat(',')) return bad("sub-array field '" + f.name + "' is not supported");
          if (!lit.eat(')')) return bad("expected ')'");
          if (!TypeOf(type, &f.type, &f.size, &err)) return bad("field '" + f.name + "': " + err);
          f.offset = off;
          off += f.size;
          h.fields.push_back(f);
          lit.eat(',');
        }
        h.record_bytes = off;
      } else {
        return bad("descr must be a type string or a list of fields");
      }
    } else if (key == "fortran_order") {
      if (lit.word("True")) fortran = true;
      else if (!lit.word("False")) return bad("fortran_order must be True or False");
    } else if (key == "shape") {
      have_shape = true;
      if (!lit.eat('(')) return bad("shape must be a tuple");
      while (!lit.eat(')')) {
        uint64_t v;
        if (!lit.integer(&v)) return bad("shape entries must be integers");
        shape.push_back(v);
        lit.eat(',');
      }
    } else {
      return bad("unknown key '" + key + "'");
    }
    lit.eat(',');
  }
  if (!have_descr || !have_shape) return bad("descr and shape are required");
  if (shape.empty() || shape.size() > 2) return bad("only 1-D and 2-D arrays are supported");
  if (h.structured && shape.size() != 1) return bad("structured arrays must be 1-D");
  if (fortran && shape.size() == 2 && shape[1] > 1) return bad("Fortran-ordered 2-D arrays are not supported (save with np.ascontiguousarray)");
  h.rows = shape[0];
  h.cols = shape.size() == 2 ? shape[1] : 1;
  if (h.record_bytes == 0) return bad("zero-sized records");
  const uint64_t row_bytes = h.record_bytes * h.cols;
  if (h.rows > (size - h.data_offset) / row_bytes)
    return Status::BadInput("byte " + std::to_string(h.data_offset) + ": .npy declares " + std::to_string(h.rows) +
                            " rows of " + std::to_string(row_bytes) + " bytes but the file holds only " +
                            std::to_string((size - h.data_offset) / row_bytes) + " (truncated?)");
  return h;
}

bool NpyIsFloat(NpyType t) { return t == NpyType::kF4 || t == NpyType::kF8; }

double NpyReadDouble(const uint8_t* p, NpyType t) {
  switch (t) {
    case NpyType::kF4: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case NpyType::kF8: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default: return static_cast<double>(NpyReadInt(p, t));
  }
}

int64_t NpyReadInt(const uint8_t* p, NpyType t) {
  switch (t) {
    case NpyType::kBool:
    case NpyType::kU1: return p[0];
    case NpyType::kI1: return static_cast<int8_t>(p[0]);
    case NpyType::kI2: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case NpyType::kU2: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case NpyType::kI4: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case NpyType::kU4: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case NpyType::kI8: { int64_t v; std::memcpy(&v, p, 8); return v; }
    case NpyType::kU8: { uint64_t v; std::memcpy(&v, p, 8); return static_cast<int64_t>(v); }
    case NpyType::kF4:
    case NpyType::kF8: {
      // A float column read as an integer saturates (NaN reads 0): a cast of an
      // out-of-range float is undefined, and files are untrusted.
      const double v = NpyReadDouble(p, t);
      if (!(v == v)) return 0;
      if (v >= 9.2233720368547758e18) return std::numeric_limits<int64_t>::max();
      if (v <= -9.2233720368547758e18) return std::numeric_limits<int64_t>::min();
      return static_cast<int64_t>(v);
    }
    case NpyType::kPad: return 0;
  }
  return 0;
}

std::string FormatNpyHeader(const std::vector<std::pair<std::string, std::string>>& descr, uint64_t rows) {
  std::string d = "{'descr': [";
  for (size_t i = 0; i < descr.size(); ++i)
    d += (i ? ", " : "") + std::string("('") + descr[i].first + "', '" + descr[i].second + "')";
  d += "], 'fortran_order': False, 'shape': (" + std::to_string(rows) + ",), }";
  // Pad with spaces so that magic + length + header + '\n' is a multiple of 64.
  const size_t total = 10 + d.size() + 1;
  d.append((64 - total % 64) % 64, ' ');
  d += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(1);
  out += static_cast<char>(0);
  out += static_cast<char>(d.size() & 0xFF);
  out += static_cast<char>((d.size() >> 8) & 0xFF);
  return out + d;
}

}  // namespace saccade::io
