// saccade-cli cache list|clear|prune|limit: the native cache folder (see
// engine/io/cache_dir.h): what it holds, emptying it, keeping it under a size.
#include <ctime>
#include <nlohmann/json.hpp>

#include "app/cli/commands.h"
#include "engine/io/cache_dir.h"
#include "engine/io/native_cache.h"

namespace saccade::cli {

namespace {

class CacheCommand final : public Command {
 public:
  using Command::Command;
  void Register(CLI::App& app) override {
    sub_ = app.add_subcommand("cache", "The native cache folder: list, clear, prune to a size, set its size limit");
    sub_->add_option("--dir", dir_, "Cache folder (default: $SACCADE_CACHE_DIR, else ~/.cache/saccade)");
    sub_->require_subcommand(1);
    list_ = sub_->add_subcommand("list", "Every cache with its source, size and last use (least recently used first)");
    list_->add_flag("--json", json_, "Machine-readable output");
    clear_ = sub_->add_subcommand("clear", "Remove every cache and every abandoned temporary");
    prune_ = sub_->add_subcommand("prune", "Remove abandoned temporaries, then the least recently used caches over the limit");
    prune_->add_option("--max-size", max_size_, "Size to prune to (e.g. 20G; default: the folder's limit)");
    limit_ = sub_->add_subcommand("limit", "Show the size limit, or set it (SIZE, or 'default')");
    limit_->add_option("SIZE", limit_value_, "New limit (e.g. 50G), or 'default'");
  }

  int Run() override {
    const std::string dir = dir_.empty() ? io::DefaultCacheDir() : dir_;
    if (list_->parsed()) return List(dir);
    if (clear_->parsed()) {
      auto r = io::ClearCache(dir);
      if (!r.ok()) return Fail(r.status());
      ctx_.out << "removed " << r->removed << " cache(s), " << io::FormatByteSize(r->freed_bytes) << " from " << dir << "\n";
      return kExitOk;
    }
    if (prune_->parsed()) {
      uint64_t max = io::CacheSizeLimit(dir).bytes;
      if (!max_size_.empty()) {
        auto v = io::ParseByteSize(max_size_);
        if (!v.ok()) return Fail(Status::InvalidArgument("--max-size: " + v.status().message()));
        max = *v;
      }
      auto r = io::PruneCache(dir, max);
      if (!r.ok()) return Fail(r.status());
      ctx_.out << "removed " << r->removed << " cache(s), " << io::FormatByteSize(r->freed_bytes)
               << "; the folder holds " << io::FormatByteSize(r->kept_bytes) << " (limit "
               << io::FormatByteSize(max) << ")\n";
      return kExitOk;
    }
    if (!limit_value_.empty()) {
      uint64_t bytes = 0;
      if (limit_value_ != "default") {
        auto v = io::ParseByteSize(limit_value_);
        if (!v.ok()) return Fail(v.status());
        if (*v == 0) return Fail(Status::InvalidArgument("a limit of 0 bytes would disable the cache: use --no-cache"));
        bytes = *v;
      }
      if (Status st = io::SetCacheSizeLimit(dir, bytes); !st.ok()) return Fail(st);
    }
    const io::CacheLimit l = io::CacheSizeLimit(dir);
    ctx_.out << "limit " << io::FormatByteSize(l.bytes) << " (" << l.origin << ") for " << dir << "\n";
    return kExitOk;
  }

 private:
  int List(const std::string& dir) {
    auto listing = io::ListCache(dir);
    if (!listing.ok()) return Fail(listing.status());
    const io::CacheLimit limit = io::CacheSizeLimit(dir);
    if (json_) {
      nlohmann::json j;
      j["dir"] = dir;
      j["total_bytes"] = listing->total_bytes;
      j["limit_bytes"] = limit.bytes;
      j["limit_origin"] = limit.origin;
      j["temporaries"] = listing->temporaries;
      j["temporary_bytes"] = listing->temporary_bytes;
      j["entries"] = nlohmann::json::array();
      for (const auto& e : listing->entries)
        j["entries"].push_back({{"path", e.path}, {"source", e.source}, {"bytes", e.bytes},
                                {"events", e.events}, {"last_used_s", e.last_used_ns / 1'000'000'000}});
      ctx_.out << j.dump(2) << "\n";
      return kExitOk;
    }
    ctx_.out << dir << ": " << listing->entries.size() << " cache(s), " << io::FormatByteSize(listing->total_bytes)
             << " of a " << io::FormatByteSize(limit.bytes) << " limit (" << limit.origin << ")\n";
    for (const auto& e : listing->entries) {
      char when[32] = "?";
      const std::time_t t = static_cast<std::time_t>(e.last_used_ns / 1'000'000'000);
      std::tm tm {};
      if (localtime_r(&t, &tm)) std::strftime(when, sizeof when, "%Y-%m-%d %H:%M", &tm);
      ctx_.out << "  " << when << "  " << io::FormatByteSize(e.bytes) << "  " << e.events << " events  "
               << (e.source.empty() ? e.path : e.source) << "\n";
    }
    if (listing->temporaries)
      ctx_.out << "  " << listing->temporaries << " temporary file(s), " << io::FormatByteSize(listing->temporary_bytes)
               << " (being written, or abandoned: 'prune' removes those)\n";
    return kExitOk;
  }

  std::string dir_, max_size_, limit_value_;
  bool json_ = false;
  CLI::App *list_ = nullptr, *clear_ = nullptr, *prune_ = nullptr, *limit_ = nullptr;
};

}  // namespace

std::unique_ptr<Command> MakeCacheCommand(CommandContext ctx) { return std::make_unique<CacheCommand>(ctx); }

}  // namespace saccade::cli
