#include "engine/core/json_file.h"
#include "engine/annot/annotation_store.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/annot/saccade_json.h"
#include "engine/core/atomic_file.h"
#include "engine/io/native_cache.h"

namespace saccade::annot {

using nlohmann::json;

namespace {

Result<std::string> ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Hex(uint64_t v) { return fmt::format("{:016x}", v); }

}  // namespace

Result<DiskStamp> StampOf(const std::string& path) {
  DiskStamp s;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return s;
    return Status::IoError(fmt::format("{}: {}", path, std::strerror(errno)));
  }
  auto bytes = ReadAll(path);
  if (!bytes.ok()) return bytes.status();
  s.exists = true;
  s.size = static_cast<uint64_t>(st.st_size);
  s.mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  s.hash = io::Fnv1a64(bytes->data(), bytes->size());
  return s;
}

Status SaveAnnotations(const std::string& path, const Annotations& a, const DiskStamp& expected, bool force,
                       DiskStamp* now) {
  SACCADE_RETURN_IF_ERROR(CheckValid(a, "annotations to save"));
  if (!force) {
    auto cur = StampOf(path);
    if (!cur.ok()) return cur.status();
    // A rewrite with the same bytes (a touch, a sync tool) is not a conflict.
    const bool same = cur->exists == expected.exists && (!cur->exists || cur->hash == expected.hash);
    if (!same)
      return Status::Conflict(fmt::format(
          "{} was {} on disk since it was opened; saving would overwrite someone else's work (save under another "
          "name, or reload)",
          path, cur->exists ? (expected.exists ? "changed" : "created") : "deleted"));
  }
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically(path, FormatSaccadeJson(a)));
  auto st = StampOf(path);
  if (!st.ok()) return st.status();
  if (now) *now = *st;
  return Status::Ok();
}

std::string JournalPathFor(const std::string& annotation_path) { return annotation_path + ".journal"; }

Journal::~Journal() {
  if (fd_ >= 0) {
    (void)sync();
    ::close(fd_);
  }
}

Status Journal::start(const std::string& path, const DiskStamp& base) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  path_ = path;
  seq_ = 0;
  pending_ = false;
  // A fresh file: write the header to a temporary one and rename it over any
  // old journal, so a crash now leaves either the old journal or the new one.
  const std::string header = json({{"journal", kSaccadeFormatTag}, {"version", 1}, {"base_exists", base.exists},
                                   {"base_hash", Hex(base.hash)}})
                                 .dump() +
                             "\n";
  SACCADE_RETURN_IF_ERROR(WriteFileAtomically(path, header));
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) return Status::IoError(fmt::format("{}: cannot open the journal ({})", path, std::strerror(errno)));
  return Status::Ok();
}

Status Journal::write_line(const std::string& line) {
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Status::IoError(fmt::format("{}: cannot write the journal ({})", path_, std::strerror(errno)));
    done += static_cast<size_t>(n);
  }
  pending_ = true;
  return Status::Ok();
}

Status Journal::append(const Command& c) {
  if (fd_ < 0) return Status::Failure("the journal is not open");
  json edits = json::array();
  for (const auto& e : c.edits) edits.push_back({{"id", e.id}, {"after", e.after ? ToJson(*e.after) : json()}});
  json line = {{"seq", ++seq_}, {"name", c.name}, {"edits", edits}};
  if (c.labels_after) line["labels"] = ToJson(*c.labels_after);
  if (c.cameras_after) line["cameras"] = ToJson(*c.cameras_after);
  return write_line(DumpJson(line) + "\n");
}

Status Journal::sync() {
  if (fd_ < 0 || !pending_) return Status::Ok();
  if (::fdatasync(fd_) != 0)
    return Status::IoError(fmt::format("{}: cannot sync the journal ({})", path_, std::strerror(errno)));
  pending_ = false;
  return Status::Ok();
}

void Journal::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!path_.empty()) ::unlink(path_.c_str());
  seq_ = 0;
  pending_ = false;
}

bool HasJournal(const std::string& annotation_path) {
  std::ifstream in(JournalPathFor(annotation_path));
  std::string header, first;
  return in && std::getline(in, header) && std::getline(in, first) && !first.empty();
}

Result<Recovery> RecoverJournal(const std::string& annotation_path) {
  const std::string jpath = JournalPathFor(annotation_path);
  auto text = ReadAll(jpath);
  if (!text.ok()) return text.status();
  std::vector<std::string> lines;
  std::istringstream in(*text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const bool ends_clean = !text->empty() && text->back() == '\n';
  if (lines.empty()) return Status::BadInput(jpath + ": empty journal");
  json header = json::parse(lines[0], nullptr, false);
  if (header.is_discarded() || !header.is_object() || JsonValueOr<std::string>(header, "journal", "") != kSaccadeFormatTag)
    return Status::BadInput(jpath + ":1: not a Saccade annotation journal");

  auto stamp = StampOf(annotation_path);
  if (!stamp.ok()) return stamp.status();
  if (stamp->exists != JsonValueOr(header, "base_exists", false) ||
      (stamp->exists && Hex(stamp->hash) != JsonValueOr<std::string>(header, "base_hash", "")))
    return Status::Conflict(fmt::format("{}: the journal continues another version of {} than the one on disk; its "
                                        "edits were not applied",
                                        jpath, annotation_path));
  Recovery r;
  if (stamp->exists) {
    auto base = ReadSaccadeJson(annotation_path);
    if (!base.ok()) return base.status();
    r.annotations = std::move(base).value();
    std::sort(r.annotations.objects.begin(), r.annotations.objects.end(),
              [](const Object& a, const Object& b) { return a.id < b.id; });
  }
  for (size_t i = 1; i < lines.size(); ++i) {
    const bool last = i + 1 == lines.size();
    const std::string where = fmt::format("{}:{}", jpath, i + 1);
    json line = json::parse(lines[i], nullptr, false);
    if (line.is_discarded() || (last && !ends_clean)) {
      if (last) {
        r.torn_tail = true;
        break;
      }
      return Status::BadInput(where + ": a damaged journal line");
    }
    Command c;
    if (!line.contains("edits") || !line["edits"].is_array()) return Status::BadInput(where + ": no edits");
    for (size_t k = 0; k < line["edits"].size(); ++k) {
      const json& e = line["edits"][k];
      if (!e.is_object() || !e.contains("id") || !e["id"].is_number_integer())
        return Status::BadInput(fmt::format("{}: edits[{}]: no object id", where, k));
      ObjectEdit oe;
      oe.id = e["id"].get<int64_t>();
      if (e.contains("after") && !e["after"].is_null()) {
        auto o = ObjectFromJson(e["after"], fmt::format("{}: edits[{}].after", where, k));
        if (!o.ok()) return o.status();
        oe.after = std::move(o).value();
      }
      c.edits.push_back(std::move(oe));
    }
    if (line.contains("labels")) {
      auto l = LabelsFromJson(line["labels"], where + ": labels");
      if (!l.ok()) return l.status();
      c.labels_after = std::move(l).value();
    }
    if (line.contains("cameras")) {
      auto cams = CamerasFromJson(line["cameras"], where + ": cameras");
      if (!cams.ok()) return cams.status();
      c.cameras_after = std::move(cams).value();
    }
    ApplyAfter(c, &r.annotations);
    ++r.commands;
  }
  return r;
}

}  // namespace saccade::annot
