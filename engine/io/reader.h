// EventReader: one decoder of one file format, and the registry that picks the
// reader for a file by its content first and its extension second.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/progress.h"
#include "engine/core/status.h"
#include "engine/io/decode_sink.h"
#include "engine/io/read_options.h"
#include "engine/io/recording.h"

namespace saccade::io {

class EventReader {
 public:
  virtual ~EventReader() = default;
  // Facts known from the header (geometry may be 0 x 0 when the file does not say).
  const SourceInfo& info() const { return info_; }
  // Decodes the whole file into `sink` in time order. A damaged file fails with the
  // path and byte offset (or line / dataset); with ReadOptions::salvage the reader
  // instead stops at the damage, adds a warning to info() and returns Ok.
  virtual Status decode(DecodeSink& sink, const Progress& progress) = 0;

 protected:
  SourceInfo info_;
};

struct ReaderFormat {
  std::string name;                     // "raw", "dat", "aedat4", "hdf5", "csv", "npy"
  std::string description;              // one line for --help and error messages
  std::vector<std::string> extensions;  // lower case, with the dot: ".raw"
  // True if the first bytes of the file (up to 64 KiB) look like this format.
  std::function<bool(const std::string& head)> sniff;
  std::function<Result<std::unique_ptr<EventReader>>(const std::string& path, const ReadOptions& opts)> create;
};

// Every built-in reader.
const std::vector<ReaderFormat>& ReaderFormats();

// Picks the reader for `path` (content first, extension second; opts.format forces
// one) and reads its header. Says what it found when nothing matches.
Result<std::unique_ptr<EventReader>> CreateReader(const std::string& path, const ReadOptions& opts);

// Lower-case extension with the dot ("rec.RAW" -> ".raw"; "a.tar.gz" -> ".gz").
std::string LowerExtension(const std::string& path);

}  // namespace saccade::io
