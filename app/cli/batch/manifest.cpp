#include "app/cli/batch/manifest.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "engine/io/reader.h"

namespace saccade::cli::batch {

namespace fs = std::filesystem;

namespace {

// Extensions of the event recordings a folder scan picks up. Text tables (CSV,
// TXT) are left out: in a dataset folder they are far more often ground truth
// than events; list such recordings in a CSV or YAML manifest instead.
const std::set<std::string>& RecordingExtensions() {
  static const std::set<std::string> e = {".raw", ".dat", ".aedat", ".aedat4", ".h5", ".hdf5", ".hdf"};
  return e;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// A name that is also a folder name: the relative path with '/' as "__".
std::string SafeName(const std::string& rel) {
  std::string out;
  for (size_t i = 0; i < rel.size(); ++i) {
    const char c = rel[i];
    if (c == '/') out += "__";
    else if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') out += c;
    else out += '_';
  }
  return out.empty() ? std::string("sequence") : out;
}

// Splits a command-line fragment on blanks, with '...' and "..." quoting.
std::vector<std::string> SplitWords(const std::string& s) {
  std::vector<std::string> words;
  std::string cur;
  bool have = false;
  char quote = 0;
  for (char c : s) {
    if (quote) {
      if (c == quote) quote = 0;
      else cur += c;
    } else if (c == '\'' || c == '"') {
      quote = c, have = true;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      if (have) words.push_back(cur), cur.clear(), have = false;
    } else {
      cur += c, have = true;
    }
  }
  if (have) words.push_back(cur);
  return words;
}

// One line of comma-separated values, double quotes as RFC 4180 has them.
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
      else if (c == '"') quoted = false;
      else cur += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.push_back(Trim(cur)), cur.clear();
    } else {
      cur += c;
    }
  }
  cells.push_back(Trim(cur));
  return cells;
}

bool IsInteger(const std::string& s) {
  if (s.empty()) return false;
  size_t i = (s[0] == '-' || s[0] == '+') ? 1 : 0;
  if (i == s.size()) return false;
  for (; i < s.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  return true;
}

bool IsBox(const std::string& s) {
  std::stringstream ss(s);
  std::string part;
  int n = 0;
  while (std::getline(ss, part, ',')) {
    try {
      size_t used = 0;
      (void)std::stod(Trim(part), &used);
      if (used != Trim(part).size()) return false;
    } catch (const std::exception&) {
      return false;
    }
    ++n;
  }
  return n == 4;
}

// Fills the entry's path, name, args and error from its fields.
ManifestEntry MakeEntry(const fs::path& base, const std::map<std::string, std::string>& fields, std::string where) {
  ManifestEntry e;
  e.where = std::move(where);
  const auto get = [&](const std::string& k) {
    auto it = fields.find(k);
    return it == fields.end() ? std::string() : it->second;
  };
  const auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? fs::path(p) : base / p; };
  const std::string path = get("path");
  if (path.empty()) {
    e.error = e.where + ": no path";
    e.name = "entry";
    return e;
  }
  e.path = resolve(path).lexically_normal().string();
  std::string label = get("name").empty() ? path : get("name");
  const std::string suffix = "/session.saccade";  // a session is named by its folder
  if (label.size() > suffix.size() && label.compare(label.size() - suffix.size(), suffix.size(), suffix) == 0)
    label.resize(label.size() - suffix.size());
  e.name = SafeName(label);
  std::error_code ec;
  if (!fs::exists(e.path, ec)) e.error = e.where + ": " + e.path + " does not exist";

  const auto fail = [&](const std::string& m) {
    if (e.error.empty()) e.error = e.where + ": " + m;
  };
  for (const std::string& key : ManifestOverrideKeys()) {
    const std::string v = get(key);
    if (v.empty() || key == "options") continue;
    if (key == "box") {
      if (!IsBox(v)) fail("box '" + v + "' is not x0,y0,x1,y1");
      e.args.insert(e.args.end(), {"--box", v});
    } else if (key == "from" || key == "to") {
      if (!IsInteger(v)) fail(key + " '" + v + "' is not a whole number of microseconds");
      e.args.insert(e.args.end(), {"--" + key, v});
    } else {  // a file: gt, dt, frames, camera
      const std::string f = resolve(v).lexically_normal().string();
      if (!fs::exists(f, ec)) fail(key + " file " + f + " does not exist");
      e.args.insert(e.args.end(), {"--" + key, f});
    }
  }
  for (const std::string& w : SplitWords(get("options"))) e.args.push_back(w);
  return e;
}

Status CheckKeys(const std::map<std::string, std::string>& fields, const std::string& where) {
  for (const auto& [k, v] : fields) {
    if (k == "path" || k == "name") continue;
    const auto& keys = ManifestOverrideKeys();
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) {
      std::string known = "path, name";
      for (const auto& x : keys) known += ", " + x;
      return Status::InvalidArgument(where + ": unknown key '" + k + "' (known: " + known + ")");
    }
  }
  return Status::Ok();
}

Result<std::vector<ManifestEntry>> ReadCsvManifest(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return Status::IoError("cannot read manifest " + file.string());
  std::vector<ManifestEntry> out;
  std::vector<std::string> header;
  std::string line;
  for (size_t n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty() || Trim(line)[0] == '#') continue;
    std::vector<std::string> cells = SplitCsvLine(line);
    const std::string where = file.filename().string() + " line " + std::to_string(n);
    if (header.empty()) {
      for (auto& c : cells) header.push_back(Lower(c));
      if (std::find(header.begin(), header.end(), "path") == header.end())
        return Status::BadInput(where + ": the header has no 'path' column");
      std::map<std::string, std::string> keys;
      for (const auto& h : header) keys[h] = "x";
      SACCADE_RETURN_IF_ERROR(CheckKeys(keys, where));
      continue;
    }
    std::map<std::string, std::string> fields;
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i) fields[header[i]] = cells[i];
    ManifestEntry e = MakeEntry(file.parent_path(), fields, where);
    if (cells.size() > header.size() && e.error.empty())
      e.error = where + ": " + std::to_string(cells.size()) + " cells for " + std::to_string(header.size()) + " columns";
    out.push_back(std::move(e));
  }
  if (header.empty()) return Status::BadInput(file.string() + ": empty manifest (no header line)");
  return out;
}

Result<std::vector<ManifestEntry>> ReadYamlManifest(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    return Status::BadInput(file.string() + ": not YAML: " + e.what());
  }
  YAML::Node list = root.IsMap() ? root["sequences"] : root;
  if (!list || !list.IsSequence())
    return Status::BadInput(file.string() + ": expected a list of sequences (or a map with a 'sequences' list)");
  std::vector<ManifestEntry> out;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string where = file.filename().string() + " line " + std::to_string(n.Mark().line + 1);
    std::map<std::string, std::string> fields;
    try {
      if (n.IsScalar()) {
        fields["path"] = n.as<std::string>();
      } else if (n.IsMap()) {
        for (const auto& kv : n) {
          const std::string k = Lower(kv.first.as<std::string>());
          if (kv.second.IsSequence()) {
            std::string joined;
            const bool words = k == "options";
            for (const auto& x : kv.second) joined += (joined.empty() ? "" : words ? " " : ",") + x.as<std::string>();
            fields[k] = joined;
          } else {
            fields[k] = kv.second.as<std::string>();
          }
        }
      } else {
        return Status::BadInput(where + ": a sequence is a path or a map with 'path'");
      }
    } catch (const YAML::Exception& e) {
      return Status::BadInput(where + ": " + e.what());
    }
    SACCADE_RETURN_IF_ERROR(CheckKeys(fields, where));
    out.push_back(MakeEntry(file.parent_path(), fields, where));
  }
  return out;
}

std::vector<ManifestEntry> ScanFolder(const fs::path& root) {
  std::vector<std::string> found;
  std::error_code ec;
  fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string name = p.filename().string();
    if (it->is_directory(ec)) {
      // Hidden folders, a batch's own results and a session's streams are not sequences.
      if (name.empty() || name[0] == '.' || fs::exists(p / "batch.json") || fs::exists(p / "session.saccade")) {
        if (fs::exists(p / "session.saccade") && name[0] != '.') found.push_back((p / "session.saccade").string());
        it.disable_recursion_pending();
      }
      continue;
    }
    if (name == "session.saccade" || RecordingExtensions().count(io::LowerExtension(p.string())))
      found.push_back(p.string());
  }
  std::sort(found.begin(), found.end());
  std::vector<ManifestEntry> out;
  for (const std::string& f : found) {
    const std::string rel = fs::relative(f, root).string();
    out.push_back(MakeEntry(root, {{"path", rel}}, rel));
  }
  return out;
}

}  // namespace

const std::vector<std::string>& ManifestOverrideKeys() {
  static const std::vector<std::string> k = {"box", "gt", "dt", "frames", "camera", "from", "to", "options"};
  return k;
}

Result<Manifest> ReadManifest(const std::string& path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec).lexically_normal();
  if (!fs::exists(abs, ec)) return Status::NotFound("manifest " + path + " does not exist");
  Manifest m;
  m.source = abs.string();
  if (fs::is_directory(abs, ec)) {
    m.entries = ScanFolder(abs);
    if (m.entries.empty())
      return Status::BadInput(path + ": no session.saccade or event recording (.raw .dat .aedat .aedat4 .h5) below it");
  } else {
    const std::string ext = io::LowerExtension(abs.string());
    Result<std::vector<ManifestEntry>> r = ext == ".yaml" || ext == ".yml" ? ReadYamlManifest(abs)
                                           : ext == ".csv" || ext == ".txt"
                                               ? ReadCsvManifest(abs)
                                               : Result<std::vector<ManifestEntry>>(Status::BadInput(
                                                     path + ": a manifest is a folder, a .csv or a .yaml list"));
    if (!r.ok()) return r.status();
    m.entries = std::move(r).value();
    if (m.entries.empty()) return Status::BadInput(path + ": the manifest lists no sequence");
  }
  std::map<std::string, std::string> seen;
  for (const auto& e : m.entries) {
    auto [it, fresh] = seen.emplace(e.name, e.where);
    if (!fresh)
      return Status::BadInput(e.where + ": the name '" + e.name + "' is also " + it->second +
                              "'s; give one of them a 'name'");
  }
  return m;
}

}  // namespace saccade::cli::batch
