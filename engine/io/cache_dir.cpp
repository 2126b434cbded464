#include "engine/io/cache_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"
#include "engine/core/log.h"
#include "engine/io/native_cache.h"

namespace saccade::io {

namespace fs = std::filesystem;

namespace {

bool IsCacheName(const std::string& name) {
  const std::string ext = kCacheExtension;
  return name.size() > ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0;
}

// "<name>.sxc.tmp.<pid>": a cache being written, or abandoned.
bool IsTemporaryName(const std::string& name) { return name.find(std::string(kCacheExtension) + ".tmp.") != std::string::npos; }

// The source path and event count recorded in a cache's header and metadata.
void ReadCacheFacts(const std::string& path, CacheEntry* e) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  CacheHeader h;
  if (::pread(fd, &h, sizeof h, 0) == static_cast<ssize_t>(sizeof h) && std::memcmp(h.magic, kCacheMagic, 8) == 0 &&
      h.meta_bytes < (64u << 20)) {
    e->events = h.event_count;
    std::string meta(h.meta_bytes, '\0');
    if (::pread(fd, meta.data(), meta.size(), static_cast<off_t>(h.meta_offset)) == static_cast<ssize_t>(meta.size())) {
      try {
        e->source = nlohmann::json::parse(meta).value("path", "");
      } catch (const std::exception&) {
      }
    }
  }
  ::close(fd);
}

// Whether a writer holds the file (see the header): a lock we get means no one does.
bool HeldByWriter(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // also drops a lock we took
  return held;
}

}  // namespace

Result<CacheListing> ListCache(const std::string& dir) {
  CacheListing out;
  out.dir = dir;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return out;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    struct stat st {};
    if (::stat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (IsTemporaryName(name)) {
      ++out.temporaries;
      out.temporary_bytes += static_cast<uint64_t>(st.st_size);
      continue;
    }
    if (!IsCacheName(name)) continue;
    CacheEntry e;
    e.path = it->path().string();
    e.bytes = static_cast<uint64_t>(st.st_size);
    e.last_used_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
    ReadCacheFacts(e.path, &e);
    out.total_bytes += e.bytes;
    out.entries.push_back(std::move(e));
  }
  if (ec) return Status::IoError("cannot list the cache folder " + dir + ": " + ec.message());
  std::sort(out.entries.begin(), out.entries.end(), [](const CacheEntry& a, const CacheEntry& b) {
    return a.last_used_ns != b.last_used_ns ? a.last_used_ns < b.last_used_ns : a.path < b.path;
  });
  return out;
}

uint64_t RemoveAbandonedTemporaries(const std::string& dir) {
  uint64_t freed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!IsTemporaryName(name) || HeldByWriter(it->path().string())) continue;
    struct stat st {};
    if (::stat(it->path().c_str(), &st) != 0) continue;
    if (::unlink(it->path().c_str()) == 0) {
      freed += static_cast<uint64_t>(st.st_size);
      LogInfo("removed {} ({}), left by a cache writer that did not finish", it->path().string(),
              FormatByteSize(static_cast<uint64_t>(st.st_size)));
    }
  }
  return freed;
}

Result<PruneResult> PruneCache(const std::string& dir, uint64_t max_bytes, const std::string& keep) {
  PruneResult r;
  r.freed_bytes = RemoveAbandonedTemporaries(dir);
  auto listing = ListCache(dir);
  if (!listing.ok()) return listing.status();
  uint64_t total = listing->total_bytes;
  std::error_code ec;
  const fs::path keep_path = keep.empty() ? fs::path() : fs::weakly_canonical(keep, ec);
  for (const CacheEntry& e : listing->entries) {
    if (total <= max_bytes) break;
    if (!keep.empty() && fs::weakly_canonical(e.path, ec) == keep_path) continue;
    // Unlinking a cache another process has mapped is safe: its mapping stays valid.
    if (::unlink(e.path.c_str()) != 0) continue;
    total -= e.bytes;
    r.freed_bytes += e.bytes;
    ++r.removed;
  }
  r.kept_bytes = total;
  return r;
}

Result<PruneResult> ClearCache(const std::string& dir) { return PruneCache(dir, 0); }

CacheLimit CacheSizeLimit(const std::string& dir) {
  if (const char* env = std::getenv("SACCADE_CACHE_MAX_SIZE"); env && *env) {
    auto v = ParseByteSize(env);
    if (v.ok()) return {*v, "environment"};
    LogWarn("SACCADE_CACHE_MAX_SIZE: {}", v.status().message());
  }
  const fs::path settings = fs::path(dir) / "settings.json";
  std::error_code ec;
  if (fs::exists(settings, ec)) {
    auto j = ReadJsonFile(settings.string());
    if (j.ok() && j->contains("max_bytes") && (*j)["max_bytes"].is_number_unsigned())
      return {(*j)["max_bytes"].get<uint64_t>(), "settings"};
  }
  uint64_t fs_bytes = 0;
  struct statvfs sv {};
  fs::path probe = dir;
  while (!probe.empty() && !fs::exists(probe, ec)) probe = probe.parent_path();
  if (::statvfs(probe.empty() ? "." : probe.c_str(), &sv) == 0)
    fs_bytes = static_cast<uint64_t>(sv.f_blocks) * sv.f_frsize;
  return {std::max<uint64_t>(uint64_t{1} << 30, fs_bytes / 10), "default"};
}

Status SetCacheSizeLimit(const std::string& dir, uint64_t bytes) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError("cannot create the cache folder " + dir + ": " + ec.message());
  const fs::path settings = fs::path(dir) / "settings.json";
  if (bytes == 0) {
    fs::remove(settings, ec);
    return Status::Ok();
  }
  nlohmann::json j = {{"max_bytes", bytes}};
  return WriteFileAtomically(settings.string(), j.dump(2) + "\n");
}

void TouchCache(const std::string& path) { ::utimensat(AT_FDCWD, path.c_str(), nullptr, 0); }

Result<uint64_t> ParseByteSize(const std::string& text) {
  size_t i = 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  size_t j = i;
  while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.')) ++j;
  const auto bad = [&] {
    return Status::InvalidArgument("'" + text + "' is not a size (a number with an optional K, M, G or T, e.g. 20G)");
  };
  if (j == i) return bad();
  double v = 0;
  try {
    v = std::stod(text.substr(i, j - i));
  } catch (const std::exception&) {
    return bad();
  }
  std::string unit;
  for (size_t k = j; k < text.size(); ++k)
    if (!std::isspace(static_cast<unsigned char>(text[k]))) unit += static_cast<char>(std::toupper(static_cast<unsigned char>(text[k])));
  double mult = 1;
  if (unit.empty() || unit == "B") mult = 1;
  else if (unit == "K" || unit == "KB" || unit == "KIB") mult = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MIB") mult = 1024.0 * 1024;
  else if (unit == "G" || unit == "GB" || unit == "GIB") mult = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "TB" || unit == "TIB") mult = 1024.0 * 1024 * 1024 * 1024;
  else return bad();
  const double bytes = v * mult;
  if (!std::isfinite(bytes) || bytes > 1.8e19) return bad();
  return static_cast<uint64_t>(std::llround(bytes));
}

std::string FormatByteSize(uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024 && u < 4) {
    v /= 1024;
    ++u;
  }
  char buf[32];
  if (u == 0) std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
  else std::snprintf(buf, sizeof buf, "%.1f %s", v, units[u]);
  return buf;
}

void MaintainCache(const std::string& dir, const std::string& keep) {
  const CacheLimit limit = CacheSizeLimit(dir);
  auto r = PruneCache(dir, limit.bytes, keep);
  if (!r.ok()) {
    LogWarn("{}", r.status().message());
  } else if (r->removed > 0) {
    LogInfo("cache folder over its {} limit: removed {} least recently used cache(s), {}", FormatByteSize(limit.bytes),
            r->removed, FormatByteSize(r->freed_bytes));
  }
}

}  // namespace saccade::io
