// Helpers shared by the readers: mapping the input, progress over bytes, the
// salvage rule.
#pragma once

#include <memory>
#include <string>

#include "engine/core/mapped_file.h"
#include "engine/core/progress.h"
#include "engine/io/recording.h"

namespace saccade::io {

// Maps `path` for reading; errors name the path.
Result<std::shared_ptr<const MappedFile>> MapInput(const std::string& path);

// A reader met damage. Without salvage the error (prefixed with the path) is
// returned; with salvage a warning saying how much was kept goes into `info` and
// Ok is returned so the reader can stop cleanly.
Status DamageOrSalvage(const Status& damage, bool salvage, uint64_t events_kept, SourceInfo* info);

// "Cancelled" with the path, for readers whose progress callback asked to stop.
Status CancelledReading(const std::string& path);

}  // namespace saccade::io
