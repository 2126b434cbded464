#include "tests/support/event_encoders.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include "tests/support/test_data.h"

namespace saccade::test {

namespace {
template <class W>
void Put(std::vector<uint8_t>* out, W w) {
  const size_t n = out->size();
  out->resize(n + sizeof(W));
  std::memcpy(out->data() + n, &w, sizeof(W));
}
}  // namespace

std::vector<uint8_t> EncodeEvt2(const std::vector<Event>& ev, const std::vector<io::Trigger>& tr) {
  std::vector<uint8_t> out;
  int64_t high = -1;
  size_t ti = 0;
  const auto time_high = [&](int64_t t) {
    if ((t >> 6) != high) {
      high = t >> 6;
      Put(&out, static_cast<uint32_t>((0x8u << 28) | (high & 0x0FFFFFFF)));
    }
  };
  for (size_t i = 0; i <= ev.size(); ++i) {
    while (ti < tr.size() && (i == ev.size() || tr[ti].t_us <= ev[i].t_us)) {
      time_high(tr[ti].t_us);
      Put(&out, static_cast<uint32_t>((0xAu << 28) | (tr[ti].t_us & 0x3F) << 22 | (tr[ti].id & 0x1F) << 8 |
                                      (tr[ti].value & 1)));
      ++ti;
    }
    if (i == ev.size()) break;
    time_high(ev[i].t_us);
    Put(&out, static_cast<uint32_t>((ev[i].polarity ? 1u : 0u) << 28 | (ev[i].t_us & 0x3F) << 22 |
                                    static_cast<uint32_t>(ev[i].x) << 11 | ev[i].y));
  }
  return out;
}

std::vector<uint8_t> EncodeEvt21(const std::vector<Event>& ev, bool legacy) {
  std::vector<uint8_t> out;
  const auto put64 = [&](uint64_t w) {
    if (legacy) {
      Put(&out, static_cast<uint32_t>(w >> 32));
      Put(&out, static_cast<uint32_t>(w));
    } else {
      Put(&out, w);
    }
  };
  int64_t high = -1;
  size_t i = 0;
  while (i < ev.size()) {
    const Event& e = ev[i];
    if ((e.t_us >> 6) != high) {
      high = e.t_us >> 6;
      put64((uint64_t{0x8} << 60) | (static_cast<uint64_t>(high & 0x0FFFFFFF) << 32));
    }
    const uint32_t base = e.x & ~31u;
    uint32_t valid = 0;
    size_t j = i;
    while (j < ev.size() && ev[j].t_us == e.t_us && ev[j].y == e.y && ev[j].polarity == e.polarity &&
           (ev[j].x & ~31u) == base && !(valid >> (ev[j].x - base) & 1) &&
           (j == i || ev[j].x > ev[j - 1].x)) {
      valid |= 1u << (ev[j].x - base);
      ++j;
    }
    put64((static_cast<uint64_t>(e.polarity ? 1 : 0) << 60) | (static_cast<uint64_t>(e.t_us & 0x3F) << 54) |
          (static_cast<uint64_t>(base) << 43) | (static_cast<uint64_t>(e.y) << 32) | valid);
    i = j;
  }
  return out;
}

void Evt3Encoder::put(uint32_t type, uint32_t payload, std::vector<uint8_t>* out) {
  Put(out, static_cast<uint16_t>(type << 12 | (payload & 0xFFF)));
}

void Evt3Encoder::set_time(int64_t t, std::vector<uint8_t>* out) {
  const int64_t H = t >> 12;
  const uint32_t L = static_cast<uint32_t>(t & 0xFFF);
  if (!started_) {
    word_ = static_cast<uint32_t>(H & 0xFFF);
    base_ = H;
    put(0x8, word_, out);
    put(0x6, L, out);
    low_ = L;
    started_ = true;
    return;
  }
  if (H == base_ && L == low_) return;
  int64_t k = H - base_ - (L < low_ ? 1 : 0);  // the TIME_LOW below carries one step itself
  while (k > 0) {
    const int64_t step = std::min<int64_t>(k, 2047);
    word_ = static_cast<uint32_t>((word_ + step) & 0xFFF);
    put(0x8, word_, out);
    base_ += step;
    k -= step;
  }
  if (L < low_) ++base_;
  put(0x6, L, out);
  low_ = L;
}

void Evt3Encoder::append(const std::vector<Event>& ev, const std::vector<io::Trigger>& tr, std::vector<uint8_t>* out) {
  size_t ti = 0;
  size_t i = 0;
  while (i <= ev.size()) {
    while (ti < tr.size() && (i == ev.size() || tr[ti].t_us <= ev[i].t_us)) {
      set_time(tr[ti].t_us, out);
      put(0xA, static_cast<uint32_t>((tr[ti].id & 0xF) << 8 | (tr[ti].value & 1)), out);
      ++ti;
    }
    if (i == ev.size()) break;
    const Event& e = ev[i];
    set_time(e.t_us, out);
    if (e.y != y_) {
      put(0x0, e.y, out);
      y_ = e.y;
    }
    // A run of consecutive x with the same t, y, polarity becomes vectors.
    size_t j = i + 1;
    while (j < ev.size() && j - i < 12 && ev[j].t_us == e.t_us && ev[j].y == e.y && ev[j].polarity == e.polarity &&
           ev[j].x == ev[j - 1].x + 1)
      ++j;
    if (j - i >= 3) {
      put(0x3, static_cast<uint32_t>((e.polarity ? 1 : 0) << 11 | e.x), out);
      put(0x4, (1u << (j - i)) - 1, out);
      i = j;
    } else {
      put(0x2, static_cast<uint32_t>((e.polarity ? 1 : 0) << 11 | e.x), out);
      ++i;
    }
  }
}

std::vector<uint8_t> EncodeEvt3(const std::vector<Event>& ev, const std::vector<io::Trigger>& tr) {
  std::vector<uint8_t> out;
  Evt3Encoder().append(ev, tr, &out);
  return out;
}

std::string RawFile(const std::vector<std::string>& header_lines, const std::vector<uint8_t>& payload, bool end_line) {
  std::string s;
  for (const auto& l : header_lines) s += "% " + l + "\n";
  if (end_line) s += "% end\n";
  s.append(reinterpret_cast<const char*>(payload.data()), payload.size());
  return s;
}

std::string WriteScratchFile(const std::string& name, const std::string& bytes) {
  const std::string p = ScratchDir("") + "/" + name;
  WriteFile(p, bytes);
  return p;
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace saccade::test
