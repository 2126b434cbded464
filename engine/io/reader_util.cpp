#include "engine/io/reader_util.h"

#include "engine/core/log.h"

namespace saccade::io {

Result<std::shared_ptr<const MappedFile>> MapInput(const std::string& path) { return MappedFile::Open(path); }

Status DamageOrSalvage(const Status& damage, bool salvage, uint64_t kept, SourceInfo* info) {
  if (!salvage) return damage.WithContext(info->path);
  const std::string w = "salvaged: kept the " + std::to_string(kept) + " events before the damage; " + damage.message();
  info->warnings.push_back(w);
  LogWarn("{}: {}", info->path, w);
  return Status::Ok();
}

Status CancelledReading(const std::string& path) { return Status::Cancelled(path + ": reading cancelled"); }

}  // namespace saccade::io
