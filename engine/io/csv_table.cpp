#include "engine/io/csv_table.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>

namespace saccade::io {

namespace {

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  if (sep == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i == line.size()) break;
      const size_t b = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      out.push_back(line.substr(b, i - b));
    }
    return out;
  }
  size_t b = 0;
  while (true) {
    const size_t e = line.find(sep, b);
    std::string f = line.substr(b, e == std::string::npos ? std::string::npos : e - b);
    const size_t l = f.find_first_not_of(" \t"), r = f.find_last_not_of(" \t");
    out.push_back(l == std::string::npos ? "" : f.substr(l, r - l + 1));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return out;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool HasLetters(const std::vector<std::string>& fields) {
  for (const auto& f : fields) {
    double d;
    const auto r = std::from_chars(f.data(), f.data() + f.size(), d);
    if (r.ec != std::errc() || r.ptr != f.data() + f.size()) return true;
  }
  return false;
}

}  // namespace

Result<CsvTable> CsvTable::Read(const std::string& path, const std::vector<std::string>& default_header) {
  std::ifstream f(path);
  if (!f) return Status::NotFound(path + ": cannot open");
  CsvTable t;
  t.path_ = path;
  std::string line;
  size_t line_no = 0;
  char sep = ',';
  bool have_header = false;
  while (std::getline(f, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!have_header) {
      sep = line.find(',') != std::string::npos ? ',' : line.find('\t') != std::string::npos ? '\t' : ' ';
      std::vector<std::string> fields = Split(line, sep);
      have_header = true;
      if (HasLetters(fields)) {
        for (auto& h : fields) t.header_.push_back(Lower(h));
        continue;
      }
      if (default_header.empty())
        return Status::BadInput(path + ": line " + std::to_string(line_no) + ": expected a header line naming the columns");
      t.header_ = default_header;
    }
    std::vector<std::string> fields = Split(line, sep);
    if (fields.size() < t.header_.size())
      return Status::BadInput(path + ": line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                              " fields, the header names " + std::to_string(t.header_.size()));
    t.cells_.push_back(std::move(fields));
    t.lines_.push_back(line_no);
  }
  if (!have_header) return Status::BadInput(path + ": no lines");
  return t;
}

int CsvTable::column(const std::vector<std::string>& aliases) const {
  for (const auto& a : aliases)
    for (size_t i = 0; i < header_.size(); ++i)
      if (header_[i] == a) return static_cast<int>(i);
  return -1;
}

Result<int> CsvTable::require(const std::vector<std::string>& aliases) const {
  const int c = column(aliases);
  if (c >= 0) return c;
  std::string names;
  for (const auto& a : aliases) names += (names.empty() ? "" : " or ") + a;
  std::string have;
  for (const auto& h : header_) have += (have.empty() ? "" : ",") + h;
  return Status::BadInput(path_ + ": no column " + names + " (header: " + have + ")");
}

Result<double> CsvTable::number(size_t row, int col) const {
  const std::string& s = cells_[row][static_cast<size_t>(col)];
  double v = 0;
  const char* b = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
  const auto r = std::from_chars(b, s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size())
    return Status::BadInput(path_ + ": line " + std::to_string(lines_[row]) + ": column " + header_[static_cast<size_t>(col)] +
                            " '" + s + "' is not a number");
  return v;
}

}  // namespace saccade::io
