#include "engine/core/json_file.h"
#include "engine/session/session_file.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/core/atomic_file.h"
#include "engine/core/time_range.h"

namespace saccade {

namespace fs = std::filesystem;

std::string SessionFile::resolve(const std::string& rel) const {
  if (rel.empty()) return "";
  const fs::path p(rel);
  return p.is_absolute() ? p.string() : (fs::path(folder) / p).lexically_normal().string();
}

std::string SessionFile::source(const std::string& role) const {
  auto it = sources.find(role);
  return it == sources.end() ? "" : resolve(it->second);
}

int64_t SessionFile::offset_us(const std::string& role) const {
  auto it = offsets_us.find(role);
  return it == offsets_us.end() ? 0 : it->second;
}

Result<std::string> SessionFile::events_source() const {
  const std::string events = source("events");
  if (events.empty()) return Status::BadInput(path + ": the session has no \"events\" source");
  return events;
}

std::vector<std::string> SessionFile::outside_entries() const {
  std::vector<std::string> out;
  const fs::path base = fs::path(folder).lexically_normal();
  const auto check = [&](const std::string& key, const std::string& entry) {
    if (entry.empty()) return;
    const fs::path p = fs::path(entry).is_absolute() ? fs::path(entry).lexically_normal() : (base / entry).lexically_normal();
    const fs::path inside = p.lexically_relative(base);
    if (inside.empty() || *inside.begin() == "..") out.push_back(key + " = " + entry);
  };
  for (const auto& [role, p] : sources) check("sources." + role, p);
  for (const auto& [kind, p] : gt) check("gt." + kind, p);
  check("rig", rig);
  check("annotations", annotations);
  return out;
}

std::string SessionFile::entry_for(const std::string& absolute) const {
  if (absolute.empty()) return "";
  const fs::path p = fs::absolute(absolute).lexically_normal();
  const fs::path rel = p.lexically_relative(fs::path(folder).lexically_normal());
  // Outside the folder the entry is absolute (and, like any entry outside the
  // folder, opens only with the user's consent).
  return rel.empty() || *rel.begin() == ".." ? p.string() : rel.string();
}

SessionFile RelocateSession(const SessionFile& s, const std::string& new_path) {
  SessionFile out = s;
  out.path = fs::absolute(new_path).lexically_normal().string();
  out.folder = fs::path(out.path).parent_path().string();
  const auto move = [&](const std::string& rel) {
    return rel.empty() || fs::path(rel).is_absolute() ? rel : out.entry_for(s.resolve(rel));
  };
  for (auto& [role, p] : out.sources) p = move(p);
  for (auto& [kind, p] : out.gt) p = move(p);
  out.rig = move(s.rig);
  out.annotations = move(s.annotations);
  return out;
}

bool IsSessionFile(const std::string& path) {
  if (path.size() >= 8 && path.compare(path.size() - 8, 8, kSessionExtension) == 0) return true;
  std::ifstream f(path, std::ios::binary);
  char head[64] = {};
  f.read(head, sizeof(head) - 1);
  return std::string(head).find("\"saccade_session\"") != std::string::npos;
}

Result<SessionFile> ReadSessionFile(const std::string& path, bool allow_outside_paths) {
  std::ifstream f(path);
  if (!f) return Status::NotFound(path + ": cannot open session file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::parse_error& e) {
    return Status::BadInput(path + ": not valid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for any type
    return Status::BadInput(path + ": not valid JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("saccade_session"))
    return Status::BadInput(path + ": not a Saccade session (no \"saccade_session\" key)");
  SessionFile s;
  s.path = fs::absolute(path).lexically_normal().string();
  s.folder = fs::path(s.path).parent_path().string();
  try {
    s.sources = j.value("sources", std::map<std::string, std::string>{});
    s.rig = j.value("rig", "");
    s.gt = j.value("gt", std::map<std::string, std::string>{});
    s.annotations = j.value("annotations", "");
    s.board = j.value("board", nlohmann::json());
    s.scenario = j.value("scenario", nlohmann::json());
    s.view = j.value("view", nlohmann::json());
    if (const auto ro = j.find("read_options"); ro != j.end()) {
      if (!ro->is_object()) return Status::BadInput(path + ": read_options: expected an object of stream: options");
      for (const auto& [role, v] : ro->items()) {
        if (!v.is_object()) return Status::BadInput(path + ": read_options." + role + ": expected an object");
        s.read_options[role] = v;
      }
    }
  } catch (const nlohmann::json::exception& e) {
    return Status::BadInput(path + ": " + e.what());
  }
  // Whole microseconds within a year: a float would be cast without a check, and
  // nothing recorded together is that far apart.
  if (const auto it = j.find("offsets_us"); it != j.end()) {
    if (!it->is_object()) return Status::BadInput(path + ": offsets_us: expected an object of stream: microseconds");
    for (const auto& [role, v] : it->items()) {
      const bool whole = v.is_number_integer() &&
                         (v.is_number_unsigned() ? v.get<uint64_t>() <= static_cast<uint64_t>(kMaxStreamOffsetUs)
                                                 : TimeDistanceUs(v.get<int64_t>(), 0) <= static_cast<uint64_t>(kMaxStreamOffsetUs));
      if (!whole)
        return Status::BadInput(path + ": offsets_us." + role + ": expected whole microseconds within +-" +
                                std::to_string(kMaxStreamOffsetUs));
      s.offsets_us[role] = v.get<int64_t>();
    }
  }
  if (const auto outside = s.outside_entries(); !outside.empty() && !allow_outside_paths) {
    std::string list;
    for (const auto& e : outside) list += (list.empty() ? "" : "; ") + e;
    return Status::BadInput(path + ": the session refers to files outside its folder " + s.folder + " (" + list +
                            "); open it only if you trust where it came from (saccade-cli: --allow-outside-paths)");
  }
  return s;
}

Status WriteSessionFile(const std::string& path, const SessionFile& s) {
  nlohmann::json j = {{"saccade_session", 1}, {"sources", s.sources}, {"gt", s.gt}};
  if (!s.rig.empty()) j["rig"] = s.rig;
  if (!s.annotations.empty()) j["annotations"] = s.annotations;
  if (!s.offsets_us.empty()) j["offsets_us"] = s.offsets_us;
  if (!s.board.is_null()) j["board"] = s.board;
  if (!s.scenario.is_null()) j["scenario"] = s.scenario;
  if (!s.view.is_null()) j["view"] = s.view;
  if (!s.read_options.empty()) j["read_options"] = s.read_options;
  // The previous session stays intact if anything fails (a full disk, a read-only folder).
  return WriteFileAtomically(path, DumpJson(j, 2) + "\n");
}

}  // namespace saccade
