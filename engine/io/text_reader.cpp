// Text event files: Event Camera Dataset "t x y p" (t in seconds), paper 001's
// "epoch,x,y,polarity" (us), and the general form: any column order (--columns
// or the header), comma / space / tab separators, optional header line, integer
// or float fields. Lines starting with '#' or '%' are comments.
//
// Time unit, when --time-unit is auto: a header name ending in _s / _ms / _us
// (or "epoch", taken as us) decides; otherwise a fractional t in the first 1000
// lines means seconds, integer t means microseconds.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>
#include <string_view>
#include <vector>

#include "engine/io/reader.h"
#include "engine/io/text_columns.h"
#include "engine/io/reader_util.h"
#include "engine/io/readers.h"

namespace saccade::io {

namespace {

enum Col { kT = 0, kX = 1, kY = 2, kP = 3 };

struct Line {
  const char* begin;
  const char* end;
};

bool NextLine(const char*& p, const char* end, Line* line) {
  if (p >= end) return false;
  const char* nl = static_cast<const char*>(std::memchr(p, '\n', end - p));
  const char* e = nl ? nl : end;
  line->begin = p;
  line->end = (e > p && e[-1] == '\r') ? e - 1 : e;
  p = nl ? nl + 1 : end;
  return true;
}

bool IsBlankOrComment(const Line& l) {
  const char* p = l.begin;
  while (p < l.end && (*p == ' ' || *p == '\t')) ++p;
  return p == l.end || *p == '#' || *p == '%';
}

// Splits on the separator (',' or '\t'), or on runs of blanks when sep == ' '.
size_t SplitFields(const Line& l, char sep, std::array<std::string_view, 16>* out) {
  size_t n = 0;
  const char* p = l.begin;
  if (sep == ' ') {
    while (p < l.end && n < out->size()) {
      while (p < l.end && (*p == ' ' || *p == '\t')) ++p;
      if (p == l.end) break;
      const char* s = p;
      while (p < l.end && *p != ' ' && *p != '\t') ++p;
      (*out)[n++] = std::string_view(s, p - s);
    }
    return n;
  }
  while (n < out->size()) {
    const char* s = p;
    while (p < l.end && *p != sep) ++p;
    const char* a = s;
    const char* b = p;
    while (a < b && (*a == ' ' || *a == '\t')) ++a;
    while (b > a && (b[-1] == ' ' || b[-1] == '\t')) --b;
    (*out)[n++] = std::string_view(a, b - a);
    if (p == l.end) break;
    ++p;
  }
  return n;
}

bool ParseDouble(std::string_view s, double* v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Integer fast path; false if not a plain integer.
bool ParseInt(std::string_view s, int64_t* v) {
  const char* p = s.data();
  const char* e = p + s.size();
  bool neg = false;
  if (p < e && (*p == '-' || *p == '+')) neg = *p++ == '-';
  if (p == e || e - p > 18) return false;
  int64_t x = 0;
  for (; p < e; ++p) {
    const unsigned d = static_cast<unsigned>(*p - '0');
    if (d > 9) return false;
    x = x * 10 + d;
  }
  *v = neg ? -x : x;
  return true;
}

bool LooksFractional(std::string_view s) {
  return s.find_first_of(".eE") != std::string_view::npos;
}

// The meaning of each of the first four fields, as --columns takes it ("x,y,p,t"),
// from the field index of t, x, y, p.
std::string ColumnsText(const std::array<int, 4>& col) {
  static const char* kNames = "txyp";
  std::string order(4, '?');
  for (int c = 0; c < 4; ++c) order[static_cast<size_t>(col[static_cast<size_t>(c)])] = kNames[c];
  return std::string{order[0], ',', order[1], ',', order[2], ',', order[3]};
}

// What the first data lines say about each of the first four fields.
struct FieldStats {
  bool numeric = true, nondecreasing = true, integral = true, nonnegative = true;
  double min = INFINITY, max = -INFINITY, first = NAN, last = NAN;
  std::vector<double> distinct;  // up to three values
};

// The column order of a headerless file, from its values: the time is the
// non-decreasing column, the polarity the one with two values of {-1, 0, 1},
// x and y the rest in file order (swapped only when a given sensor size says
// so). The documented default t,x,y,p is kept whenever the values allow it.
ColumnGuess GuessColumnsFromStats(const std::array<FieldStats, 4>& st, int width, int height) {
  ColumnGuess g;
  const auto polarity_like = [&](int i) {
    if (!st[i].numeric || st[i].distinct.size() > 2) return false;
    for (double v : st[i].distinct)
      if (v != -1 && v != 0 && v != 1) return false;
    return true;
  };
  const auto pixel_like = [&](int i, int limit) {
    return st[i].numeric && st[i].nonnegative && st[i].max <= 65535 && (limit <= 0 || st[i].max < limit + 0.5);
  };
  struct Candidate {
    std::array<int, 4> col;  // field of t, x, y, p
    double span;
  };
  std::vector<Candidate> valid;
  std::array<int, 4> perm = {0, 1, 2, 3};
  do {
    // perm[k] = the field holding meaning k (t, x, y, p).
    const int t = perm[0], x = perm[1], y = perm[2], p = perm[3];
    if (!st[t].numeric || !st[t].nondecreasing || !polarity_like(p) || !pixel_like(x, width) || !pixel_like(y, height))
      continue;
    if (x > y && !(width > 0 && height > 0)) continue;  // x before y unless a size tells them apart
    valid.push_back({perm, st[t].last - st[t].first});
  } while (std::next_permutation(perm.begin(), perm.end()));
  const std::array<int, 4> def = {0, 1, 2, 3};
  for (const auto& c : valid)
    if (c.col == def) {
      g.col = def;
      g.certain = true;
      g.why = "t,x,y,p (the default order) fits the values";
      return g;
    }
  if (valid.empty()) {
    g.col = def;
    g.certain = false;
    g.why = "no column order fits the values (a time column that never decreases, a polarity of two values)";
    return g;
  }
  // Several fits: the widest time span, then x before y.
  std::stable_sort(valid.begin(), valid.end(), [](const Candidate& a, const Candidate& b) { return a.span > b.span; });
  g.col = valid.front().col;
  std::set<std::pair<int, int>> time_and_polarity;
  for (const auto& c : valid) time_and_polarity.insert({c.col[0], c.col[3]});
  g.certain = time_and_polarity.size() == 1;
  // Not certain: the documented default stands (reading says where it fails, and
  // the workstation asks), the fits are only reported.
  if (!g.certain) g.col = def;
  g.columns = ColumnsText(g.col);
  g.why = g.certain ? "the only non-decreasing column is the time, the two-valued one the polarity"
                    : std::to_string(time_and_polarity.size()) + " column orders fit the values; read as t,x,y,p";
  return g;
}

int ColumnOfName(std::string name, std::string* unit) {
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* u : {"_us", "_ms", "_s"}) {
    const size_t ul = std::strlen(u);
    if (name.size() > ul && name.compare(name.size() - ul, ul, u) == 0) {
      *unit = u + 1;
      name.resize(name.size() - ul);
      break;
    }
  }
  if (name == "t" || name == "ts" || name == "time" || name == "timestamp" || name == "epoch") {
    if (name == "epoch" && unit->empty()) *unit = "us";
    return kT;
  }
  if (name == "x") return kX;
  if (name == "y") return kY;
  if (name == "p" || name == "pol" || name == "polarity" || name == "on") return kP;
  return -1;
}

// The common line "t,x,y,p" of integers (in any column order), parsed in one pass
// with no splitting. Returns false (and consumes nothing) for anything else, which
// then goes through the general path. On success *p is past the newline.
inline bool FastIntegerLine(const char*& p, const char* end, char sep, const std::array<int, 4>& col,
                            int64_t out[4]) {
  const char* q = p;
  int64_t v[4];
  for (int k = 0; k < 4; ++k) {
    if (sep == ' ')
      while (q < end && (*q == ' ' || *q == '\t')) ++q;
    bool neg = false;
    if (q < end && *q == '-') {
      neg = true;
      ++q;
    }
    const char* digits = q;
    int64_t x = 0;
    while (q < end && static_cast<unsigned>(*q - '0') <= 9) {
      if (q - digits == 18) return false;  // 19 digits and more may overflow: the general path
      x = x * 10 + (*q++ - '0');
    }
    if (q == digits) return false;
    v[k] = neg ? -x : x;
    if (k < 3) {
      if (sep == ' ') {
        if (q == end || (*q != ' ' && *q != '\t')) return false;
      } else {
        if (q == end || *q != sep) return false;
        ++q;
      }
    }
  }
  if (q < end && *q == '\r') ++q;
  if (q < end) {
    if (*q != '\n') return false;
    ++q;
  }
  for (int c = 0; c < 4; ++c) out[c] = v[col[c]];
  p = q;
  return true;
}

class TextReader final : public EventReader {
 public:
  static Result<std::unique_ptr<EventReader>> Create(const std::string& path, const ReadOptions& opts) {
    auto file = MapInput(path);
    if (!file.ok()) return file.status();
    std::unique_ptr<TextReader> r(new TextReader());
    r->file_ = *file;
    r->opts_ = opts;
    SACCADE_RETURN_IF_ERROR(r->inspect(path));
    return std::unique_ptr<EventReader>(std::move(r));
  }

  Status decode(DecodeSink& sink, const Progress& progress) override {
    const char* p = reinterpret_cast<const char*>(file_->data()) + data_offset_;
    const char* end = reinterpret_cast<const char*>(file_->data()) + file_->size();
    file_->advise_sequential(data_offset_, file_->size() - data_offset_);
    EventBatch batch(&sink);
    std::vector<float> sub;
    if (opts_.subpixel) sub.reserve(2 * EventBatch::kCapacity);
    std::array<std::string_view, 16> f;
    uint64_t line_no = first_data_line_;
    int64_t last_t = INT64_MIN;
    const int need = 1 + *std::max_element(col_.begin(), col_.end());
    Line l;
    Status damage;
    const auto flush = [&]() -> Status {
      SACCADE_RETURN_IF_ERROR(batch.flush());
      if (!sub.empty()) {
        SACCADE_RETURN_IF_ERROR(sink.on_subpixel(sub.data(), sub.size() / 2));
        sub.clear();
      }
      return Status::Ok();
    };
    // The one-pass parser reads exactly four fields: only when t, x, y, p are the first four.
    const bool fast = time_scale_ == 1.0 && !opts_.subpixel && need == 4;
    int64_t v[4];
    while (p < end) {
      if (fast && FastIntegerLine(p, end, sep_, col_, v)) {
        ++line_no;
        if (v[kT] < last_t || v[kX] < 0 || v[kY] < 0 || v[kX] > 65535 || v[kY] > 65535) {
          // Let the general path below produce the message for this line.
          const char* back = p - 1;
          while (back > reinterpret_cast<const char*>(file_->data()) && back[-1] != '\n') --back;
          p = back;
          --line_no;
        } else {
          last_t = v[kT];
          if (batch.room() == 0) {
            SACCADE_RETURN_IF_ERROR(flush());
            if (!progress.report(static_cast<double>(p - reinterpret_cast<const char*>(file_->data())) / file_->size(),
                                 "parsing"))
              return CancelledReading(info_.path);
          }
          batch.push(Event(v[kT], static_cast<uint16_t>(v[kX]), static_cast<uint16_t>(v[kY]), v[kP] > 0 ? 1 : 0));
          continue;
        }
      }
      if (!NextLine(p, end, &l)) break;
      const uint64_t this_line = line_no++;
      if (l.begin == l.end || IsBlankOrComment(l)) continue;
      const size_t n = SplitFields(l, sep_, &f);
      const auto bad = [&](const std::string& why) {
        return Status::BadInput("line " + std::to_string(this_line) + ": " + why + ": \"" +
                                std::string(l.begin, std::min<size_t>(l.end - l.begin, 80)) + "\"");
      };
      if (static_cast<int>(n) < need) {
        damage = bad("expected " + std::to_string(need) + " fields, found " + std::to_string(n));
        break;
      }
      int64_t t = 0;
      const std::string_view ft = f[col_[kT]];
      int64_t ti;
      if (time_scale_ == 1.0 && ParseInt(ft, &ti)) {
        t = ti;
      } else {
        double td;
        if (!ParseDouble(ft, &td) || !std::isfinite(td)) {
          damage = bad("t '" + std::string(ft) + "' is not a number");
          break;
        }
        t = std::llround(td * time_scale_);
      }
      double xy[2];
      bool ok = true;
      for (int k = 0; k < 2 && ok; ++k) {
        const std::string_view fs = f[col_[kX + k]];
        int64_t iv;
        if (ParseInt(fs, &iv)) {
          xy[k] = static_cast<double>(iv);
        } else if (!ParseDouble(fs, &xy[k]) || !std::isfinite(xy[k])) {
          damage = bad(std::string(k == 0 ? "x" : "y") + " '" + std::string(fs) + "' is not a number");
          ok = false;
        }
      }
      if (!ok) break;
      const long xi = std::lround(xy[0]), yi = std::lround(xy[1]);
      if (xi < 0 || yi < 0 || xi > 65535 || yi > 65535) {
        damage = bad("pixel (" + std::to_string(xi) + ", " + std::to_string(yi) + ") is outside 0..65535");
        break;
      }
      double pv;
      int64_t pi;
      if (ParseInt(f[col_[kP]], &pi)) {
        pv = static_cast<double>(pi);
      } else if (!ParseDouble(f[col_[kP]], &pv)) {
        damage = bad("polarity '" + std::string(f[col_[kP]]) + "' is not a number");
        break;
      }
      if (t < last_t) {
        damage = bad("t=" + std::to_string(t) + " us is older than the previous line's t=" + std::to_string(last_t) +
                     " us (events must be time-sorted)" +
                     (guessed_ ? "; the column order " + info_.metadata["columns"] +
                                     " was a guess: pass --columns (e.g. --columns x,y,p,t)"
                               : std::string()));
        break;
      }
      last_t = t;
      if (batch.room() == 0) {
        SACCADE_RETURN_IF_ERROR(flush());
        if (!progress.report(static_cast<double>(p - reinterpret_cast<const char*>(file_->data())) / file_->size(),
                             "parsing"))
          return CancelledReading(info_.path);
      }
      batch.push(Event(t, static_cast<uint16_t>(xi), static_cast<uint16_t>(yi), pv > 0 ? 1 : 0));
      if (opts_.subpixel) {
        sub.push_back(static_cast<float>(xy[0]));
        sub.push_back(static_cast<float>(xy[1]));
      }
    }
    if (!damage.ok()) SACCADE_RETURN_IF_ERROR(DamageOrSalvage(damage, opts_.salvage, batch.emitted(), &info_));
    return flush();
  }

 private:
  TextReader() = default;

  // Reads the first lines: separator, header, column order, time unit.
  Status inspect(const std::string& path) {
    info_.path = path;
    info_.width = opts_.width;
    info_.height = opts_.height;
    const char* base = reinterpret_cast<const char*>(file_->data());
    const char* p = base;
    const char* end = base + file_->size();
    Line l;
    uint64_t line_no = 1;
    bool found = false;
    while (NextLine(p, end, &l)) {
      if (!IsBlankOrComment(l)) {
        found = true;
        break;
      }
      ++line_no;
    }
    if (!found) return Status::BadInput(path + ": no data lines (empty or only comments)");
    const std::string_view first(l.begin, l.end - l.begin);
    if (opts_.separator == "comma") sep_ = ',';
    else if (opts_.separator == "tab") sep_ = '\t';
    else if (opts_.separator == "space") sep_ = ' ';
    else sep_ = first.find(',') != std::string_view::npos ? ',' : first.find('\t') != std::string_view::npos ? '\t' : ' ';
    info_.metadata["separator"] = sep_ == ',' ? "comma" : sep_ == '\t' ? "tab" : "space";

    std::array<std::string_view, 16> f;
    const size_t n = SplitFields(l, sep_, &f);
    bool is_header = false;
    if (opts_.header == "yes") {
      is_header = true;
    } else if (opts_.header == "auto") {
      for (size_t i = 0; i < n; ++i) {
        double d;
        if (!ParseDouble(f[i], &d)) is_header = true;
      }
    }
    std::string header_unit;
    col_ = {0, 1, 2, 3};
    if (is_header) {
      std::array<int, 4> from_header = {-1, -1, -1, -1};
      std::string names;
      for (size_t i = 0; i < n; ++i) {
        std::string unit;
        const int c = ColumnOfName(std::string(f[i]), &unit);
        names += (i ? "," : "") + std::string(f[i]);
        if (c >= 0 && from_header[c] < 0) {
          from_header[c] = static_cast<int>(i);
          if (c == kT) header_unit = unit;
        }
      }
      info_.metadata["header"] = names;
      if (opts_.columns.empty()) {
        if (std::count(from_header.begin(), from_header.end(), -1) > 0)
          return Status::BadInput(path + ": line " + std::to_string(line_no) + ": header '" + names +
                                  "' does not name all of t, x, y, p; pass --columns (e.g. --columns t,x,y,p)");
        col_ = from_header;
      }
      data_offset_ = static_cast<size_t>(p - base);
      first_data_line_ = line_no + 1;
    } else {
      data_offset_ = static_cast<size_t>(l.begin - base);
      first_data_line_ = line_no;
      if (n < 4)
        return Status::BadInput(path + ": line " + std::to_string(line_no) + ": expected 4 fields (t, x, y, p), found " +
                                std::to_string(n));
      if (opts_.columns.empty()) {
        // No header and no --columns: the order from the values.
        const ColumnGuess g = GuessTextColumns(base + data_offset_, end, sep_, opts_.width, opts_.height);
        col_ = g.col;
        guessed_ = true;
        info_.metadata["columns_guess"] = std::string(g.certain ? "certain" : "uncertain") + ": " + g.why;
      }
    }
    if (!opts_.columns.empty()) {
      // --columns names the meaning of the first four fields, in order.
      for (int i = 0, pos = 0; i < 4; ++i) {
        const char c = opts_.columns[pos];
        col_[c == 't' ? kT : c == 'x' ? kX : c == 'y' ? kY : kP] = i;
        pos += 2;
      }
    }

    std::string unit = opts_.time_unit != "auto" ? opts_.time_unit : header_unit;
    if (unit.empty()) {
      // Look at t in the first 1000 data lines: written with a fraction, seconds,
      // unless every value is a whole number (microseconds written as floats,
      // "134811951.0" or "1.34811951e+08").
      const char* q = base + data_offset_;
      unit = "us";
      bool fractional = false, whole = true;
      for (int k = 0; k < 1000 && NextLine(q, end, &l);) {
        if (IsBlankOrComment(l)) continue;
        ++k;
        const size_t m = SplitFields(l, sep_, &f);
        if (static_cast<size_t>(col_[kT]) >= m || !LooksFractional(f[col_[kT]])) continue;
        fractional = true;
        double v = 0;
        if (!ParseDouble(f[col_[kT]], &v) || v != std::floor(v)) {
          whole = false;
          break;
        }
      }
      if (fractional && !whole) unit = "s";
    }
    time_scale_ = unit == "s" ? 1e6 : unit == "ms" ? 1e3 : 1.0;
    info_.metadata["time_unit"] = unit;
    const std::string ext = LowerExtension(path);
    info_.format = ext == ".txt" ? "txt" : "csv";
    info_.metadata["columns"] = ColumnsText(col_);
    return Status::Ok();
  }

  std::shared_ptr<const MappedFile> file_;
  ReadOptions opts_;
  char sep_ = ',';
  std::array<int, 4> col_ = {0, 1, 2, 3};  // field index of t, x, y, p
  bool guessed_ = false;                   // col_ came from the values (no header, no --columns)
  double time_scale_ = 1.0;                // t field -> microseconds
  size_t data_offset_ = 0;
  uint64_t first_data_line_ = 1;
};

bool LooksLikeEventText(const std::string& head) {
  if (head.empty()) return false;
  size_t printable = 0;
  for (unsigned char c : head) printable += (c >= 32 && c < 127) || c == '\n' || c == '\r' || c == '\t';
  if (printable != head.size()) return false;
  // A RAW or DAT header is text too, but starts with "% " lines followed by binary.
  return !(head.size() > 1 && head[0] == '%' && head[1] == ' ' && head.find("% evt") != std::string::npos);
}

}  // namespace

Result<TextPreview> PreviewTextFile(const std::string& path, const ReadOptions& options, size_t max_lines) {
  auto reader = TextReader::Create(path, options);
  if (!reader.ok()) return reader.status();
  const SourceInfo& info = (*reader)->info();
  TextPreview out;
  const auto meta = [&](const char* key) {
    const auto it = info.metadata.find(key);
    return it == info.metadata.end() ? std::string() : it->second;
  };
  const std::string sep = meta("separator");
  out.separator = sep == "tab" ? '\t' : sep == "space" ? ' ' : ',';
  out.header = !meta("header").empty();
  out.time_unit = meta("time_unit");
  const std::string cols = meta("columns");
  out.guess.columns = cols;
  for (int i = 0; i < 4 && 2 * i < static_cast<int>(cols.size()); ++i) {
    const char c = cols[2 * i];
    out.guess.col[c == 't' ? kT : c == 'x' ? kX : c == 'y' ? kY : kP] = i;
  }
  const std::string g = meta("columns_guess");
  out.guess.certain = g.empty() || g.rfind("certain", 0) == 0;
  out.guess.why = g.empty() ? (out.header ? "from the header" : "from --columns") : g.substr(g.find(": ") + 2);
  auto file = MapInput(path);
  if (!file.ok()) return file.status();
  const char* p = reinterpret_cast<const char*>((*file)->data());
  const char* end = p + (*file)->size();
  Line l;
  std::array<std::string_view, 16> f;
  while (out.lines.size() < max_lines && NextLine(p, end, &l)) {
    out.lines.emplace_back(l.begin, l.end);
    const size_t n = SplitFields(l, out.separator, &f);
    out.fields.emplace_back();
    for (size_t i = 0; i < n; ++i) out.fields.back().emplace_back(f[i]);
  }
  return out;
}

ColumnGuess GuessTextColumns(const char* begin, const char* end, char sep, int width, int height) {
  std::array<FieldStats, 4> st;
  std::array<std::string_view, 16> f;
  Line l;
  const char* q = begin;
  for (int k = 0; k < 2000 && NextLine(q, end, &l);) {
    if (l.begin == l.end || IsBlankOrComment(l)) continue;
    ++k;
    const size_t n = SplitFields(l, sep, &f);
    for (size_t i = 0; i < 4; ++i) {
      FieldStats& s = st[i];
      double v = 0;
      if (i >= n || !ParseDouble(f[i], &v) || !std::isfinite(v)) {
        s.numeric = false;
        continue;
      }
      if (!std::isnan(s.last) && v < s.last) s.nondecreasing = false;
      if (std::isnan(s.first)) s.first = v;
      s.last = v;
      s.min = std::min(s.min, v);
      s.max = std::max(s.max, v);
      s.integral = s.integral && v == std::floor(v);
      s.nonnegative = s.nonnegative && v >= 0;
      if (s.distinct.size() <= 2 && std::find(s.distinct.begin(), s.distinct.end(), v) == s.distinct.end())
        s.distinct.push_back(v);
    }
  }
  return GuessColumnsFromStats(st, width, height);
}


ReaderFormat TextReaderFormat() {
  ReaderFormat f;
  f.name = "csv";
  f.description = "text events: CSV / TXT with t, x, y, p columns in any order";
  f.extensions = {".csv", ".txt", ".tsv"};
  f.sniff = LooksLikeEventText;
  f.create = TextReader::Create;
  return f;
}

}  // namespace saccade::io
