// Opening what a user gives as input (a file dropped on the window, a CLI
// INPUT): a session file opens its event stream, read with the session's own
// read options; anything else is a recording. The readers below (engine/io)
// know nothing of sessions.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/progress.h"
#include "engine/io/open.h"
#include "engine/io/read_options.h"
#include "engine/session/session_file.h"

namespace saccade {

// `options` with the session's read options for `role` ("events") applied: a
// field the session sets replaces the default, and a field the caller changed
// from its default (a CLI flag) wins over the session.
Result<io::OpenOptions> WithSessionReadOptions(const SessionFile& session, const std::string& role,
                                               io::OpenOptions options);

// The fields of `read` that differ from the defaults, as a session's
// read_options entry stores them ({"columns": "x,y,p,t", "time_unit": "us"}).
nlohmann::json ChangedReadOptions(const io::ReadOptions& read);

Result<std::unique_ptr<io::Recording>> OpenEventInput(const std::string& path, const io::OpenOptions& options,
                                                      const Progress& progress = Progress());

}  // namespace saccade
