#include "engine/session/open_input.h"

#include <nlohmann/json.hpp>

namespace saccade {

nlohmann::json ChangedReadOptions(const io::ReadOptions& read) {
  const nlohmann::json now = OptionsToJson(read), def = OptionsToJson(io::ReadOptions());
  nlohmann::json out = nlohmann::json::object();
  for (auto it = now.begin(); it != now.end(); ++it)
    if (def.value(it.key(), nlohmann::json()) != it.value()) out[it.key()] = it.value();
  return out;
}

Result<io::OpenOptions> WithSessionReadOptions(const SessionFile& session, const std::string& role,
                                               io::OpenOptions options) {
  const auto it = session.read_options.find(role);
  if (it == session.read_options.end()) return options;
  io::ReadOptions merged;
  const Status st = io::ReadOptions::Fields().FromJson(it->second, &merged);
  if (!st.ok()) return Status::BadInput(session.path + ": read_options." + role + ": " + st.message());
  // The caller's own choices (what differs from the defaults) stay.
  const nlohmann::json mine = ChangedReadOptions(options.read);
  if (!mine.empty()) SACCADE_RETURN_IF_ERROR(io::ReadOptions::Fields().FromJson(mine, &merged));
  SACCADE_RETURN_IF_ERROR(merged.Check().WithContext(session.path + ": read_options." + role));
  options.read = merged;
  return options;
}

Result<std::unique_ptr<io::Recording>> OpenEventInput(const std::string& path, const io::OpenOptions& options,
                                                      const Progress& progress) {
  if (!IsSessionFile(path)) return io::OpenRecording(path, options, progress);
  auto session = ReadSessionFile(path, options.allow_outside_paths);
  if (!session.ok()) return session.status();
  auto events = session->events_source();
  if (!events.ok()) return events.status();
  auto o = WithSessionReadOptions(*session, "events", options);
  if (!o.ok()) return o.status();
  return io::OpenRecording(*events, *o, progress);
}

}  // namespace saccade
