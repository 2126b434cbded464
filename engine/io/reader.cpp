#include "engine/io/reader.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>

#include "engine/io/readers.h"

namespace saccade::io {

namespace {

std::string HeadOf(const std::string& path, size_t n) {
  std::ifstream f(path, std::ios::binary);
  std::string s(n, '\0');
  f.read(&s[0], static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(f.gcount()));
  return s;
}

std::string Describe(const std::string& head) {
  size_t printable = 0;
  for (unsigned char c : head) printable += (std::isprint(c) || c == '\n' || c == '\r' || c == '\t');
  std::string bytes;
  for (size_t i = 0; i < std::min<size_t>(8, head.size()); ++i) {
    char b[4];
    std::snprintf(b, sizeof(b), "%02x ", static_cast<unsigned char>(head[i]));
    bytes += b;
  }
  if (!bytes.empty()) bytes.pop_back();
  const bool text = !head.empty() && printable * 10 >= head.size() * 9;
  std::string s = std::string(text ? "text" : "binary") + ", starts with bytes " + bytes;
  if (text) {
    std::string line = head.substr(0, std::min(head.find('\n'), size_t{60}));
    s += " (\"" + line + "\")";
  }
  return s;
}

std::string KnownFormats() {
  std::string s;
  for (const auto& f : ReaderFormats()) s += (s.empty() ? "" : ", ") + f.name;
  return s + "; RAW encodings: evt2, evt21, evt21-legacy, evt3";
}

const ReaderFormat* FindByName(const std::string& name) {
  std::string n = name;
  if (n == "evt2" || n == "evt21" || n == "evt21-legacy" || n == "evt3") n = "raw";
  if (n == "txt" || n == "text") n = "csv";
  if (n == "h5" || n == "hdf5-dsec" || n == "hdf5-m3ed" || n == "hdf5-saccade") n = "hdf5";
  for (const auto& f : ReaderFormats())
    if (f.name == n) return &f;
  return nullptr;
}

}  // namespace

std::string LowerExtension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

const std::vector<ReaderFormat>& ReaderFormats() {
  // Order matters only for ties in sniffing: binary formats with magic bytes first.
  static const std::vector<ReaderFormat> formats = {CacheReaderFormat(), Aedat4ReaderFormat(), Aedat3ReaderFormat(),
                                                    Aedat2ReaderFormat(), Hdf5ReaderFormat(),
                                                    NpyReaderFormat(),   RawReaderFormat(),    DatReaderFormat(),
                                                    TextReaderFormat()};
  return formats;
}

namespace {

// A header that declares a sensor larger than any Saccade takes is refused before
// anything is sized from it.
Result<std::unique_ptr<EventReader>> Bounded(const std::string& path, Result<std::unique_ptr<EventReader>> r) {
  if (!r.ok()) return r;
  const SourceInfo& info = (*r)->info();
  if (info.width > kMaxSensorSide || info.height > kMaxSensorSide)
    return Status::BadInput(path + ": the header declares a " + std::to_string(info.width) + "x" +
                            std::to_string(info.height) + " sensor; Saccade takes sensors up to " +
                            std::to_string(kMaxSensorSide) + "x" + std::to_string(kMaxSensorSide) +
                            " (a damaged header?)");
  return r;
}

}  // namespace

Result<std::unique_ptr<EventReader>> CreateReader(const std::string& path, const ReadOptions& opts) {
  SACCADE_RETURN_IF_ERROR(opts.Check());
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Status::NotFound(path + ": no such file");
  if (S_ISDIR(st.st_mode))
    return Status::BadInput(path + ": is a folder; event readers take a file (image folders are frame sources)");

  if (opts.format != "auto") {
    const ReaderFormat* f = FindByName(opts.format);
    if (!f) return Status::InvalidArgument("--format '" + opts.format + "' is not a known format: " + KnownFormats());
    return Bounded(path, f->create(path, opts));
  }
  if (st.st_size == 0) return Status::BadInput(path + ": file is empty");

  const std::string head = HeadOf(path, 64 * 1024);
  const std::string ext = LowerExtension(path);
  const ReaderFormat* by_content = nullptr;
  for (const auto& f : ReaderFormats()) {
    if (!f.sniff(head)) continue;
    const bool ext_match = std::find(f.extensions.begin(), f.extensions.end(), ext) != f.extensions.end();
    if (!by_content || ext_match) by_content = &f;
    if (ext_match) break;
  }
  if (by_content) return Bounded(path, by_content->create(path, opts));
  for (const auto& f : ReaderFormats())
    if (std::find(f.extensions.begin(), f.extensions.end(), ext) != f.extensions.end())
      return Bounded(path, f.create(path, opts));
  return Status::BadInput(path + ": cannot tell the format (" + std::to_string(st.st_size) + " bytes, " +
                          Describe(head) + "). Known formats: " + KnownFormats() + ". Pass --format NAME.");
}

}  // namespace saccade::io
