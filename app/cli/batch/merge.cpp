#include "app/cli/batch/merge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "engine/core/atomic_file.h"
#include "engine/core/json_file.h"
#include "engine/eval/coco.h"
#include "engine/eval/coco_json.h"

namespace saccade::cli::batch {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* kPooled = "(pooled)";

// Scalars of a result as dotted columns; short scalar lists as "a;b;c"; long
// lists (per-estimate, per-batch, per-view detail) are left to the task's own file.
void Flatten(const json& j, const std::string& prefix, json* row, std::vector<std::string>* order) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const json& v = it.value();
    if (v.is_object()) {
      Flatten(v, key, row, order);
      continue;
    }
    if (v.is_array()) {
      if (v.size() > 4 || std::any_of(v.begin(), v.end(), [](const json& x) { return x.is_structured(); })) continue;
      std::string joined;
      for (const auto& x : v) joined += (joined.empty() ? "" : ";") + (x.is_string() ? x.get<std::string>() : x.dump());
      (*row)[key] = joined;
    } else {
      (*row)[key] = v;
    }
    if (std::find(order->begin(), order->end(), key) == order->end()) order->push_back(key);
  }
}

double Num(const json& row, const std::string& key) {
  auto it = row.find(key);
  return it != row.end() && it->is_number() ? it->get<double>() : std::nan("");
}

// Per method: counts summed, e_TTC the mean over every compared estimate of
// every sequence (each sequence's mean weighted by its count), and for the
// divergence batches the median and mean over every scored batch.
std::vector<json> PoolTtc(const std::vector<json>& rows, const std::map<std::string, std::vector<double>>& batch_errors) {
  std::vector<std::string> methods;
  for (const auto& r : rows) {
    const std::string m = r.value("method", "");
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
  }
  std::vector<json> out;
  for (const std::string& m : methods) {
    json p = {{"sequence", kPooled}, {"method", m}};
    double weighted = 0, compared_with_error = 0;
    size_t sequences = 0;
    for (const auto& r : rows) {
      if (r.value("method", "") != m) continue;
      ++sequences;
      for (const char* k : {"estimates", "valid", "compared", "unestimated", "no_ground_truth", "scored"}) {
        const double v = Num(r, k);
        if (std::isfinite(v)) p[k] = (p.contains(k) ? p[k].get<double>() : 0.0) + v;
      }
      const double e = Num(r, "e_ttc_percent"), n = Num(r, "compared");
      if (std::isfinite(e) && std::isfinite(n) && n > 0) weighted += e * n, compared_with_error += n;
    }
    p["sequences"] = sequences;
    if (compared_with_error > 0) p["e_ttc_percent"] = weighted / compared_with_error;
    if (auto it = batch_errors.find(m); it != batch_errors.end() && !it->second.empty()) {
      std::vector<double> e = it->second;
      std::sort(e.begin(), e.end());
      const size_t n = e.size();
      p["divergence_error_percent.median"] = n % 2 ? e[n / 2] : 0.5 * (e[n / 2 - 1] + e[n / 2]);
      double sum = 0;
      for (double x : e) sum += x;
      p["divergence_error_percent.mean"] = sum / static_cast<double>(n);
    }
    out.push_back(p);
  }
  return out;
}

// COCO over the pooled images of every sequence, with the parameters the tasks used.
Result<json> PoolCoco(const Plan& plan, const std::vector<size_t>& done) {
  eval::CocoData pooled;
  json params;
  size_t parts = 0;
  for (size_t i : done) {
    const std::string path = plan.TaskDir(i) + "/coco.json";
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;  // no ground truth for this sequence
    json whole;
    auto d = eval::ReadCocoData(path, &whole);
    if (!d.ok()) return d.status();
    if (params.is_null()) params = whole;
    eval::AppendCocoData(*d, &pooled);
    ++parts;
  }
  if (parts == 0) return json();
  json p = {{"sequence", kPooled}, {"sequences", parts}};
  std::vector<double> thrs;
  if (params.contains("iou_thrs"))
    for (const auto& t : params["iou_thrs"]) thrs.push_back(t.get<double>());
  if (plan.task == "detect") {
    auto ev = eval::EvaluateCoco(pooled, eval::CocoParams());
    if (!ev.ok()) return ev.status();
    json e;
    if (!thrs.empty()) {
      eval::CocoParams low;
      low.iou_thrs = thrs;
      auto ev_low = eval::EvaluateCoco(pooled, low);
      if (!ev_low.ok()) return ev_low.status();
      for (size_t t = 0; t < ev_low->T; ++t) {
        char key[32];
        std::snprintf(key, sizeof key, "AP@%g", thrs[t]);
        e[key] = ev_low->ApAtIou(t);
      }
    }
    e["AP"] = ev->stats[0];
    e["AR100"] = ev->stats[8];
    e["gt_boxes"] = pooled.gt.size();
    e["images"] = pooled.image_ids.size();
    p["eval"] = e;
  } else {
    eval::CocoParams cp;
    if (!thrs.empty()) cp.iou_thrs = thrs;
    if (params.contains("max_dets")) cp.max_dets = params["max_dets"].get<std::vector<int>>();
    cp.use_cats = params.value("use_cats", true);
    auto ev = eval::EvaluateCoco(pooled, cp);
    if (!ev.ok()) return ev.status();
    json e = eval::CocoEvaluationJson(*ev, pooled);
    e["images"] = pooled.image_ids.size();
    e["gt_boxes"] = pooled.gt.size();
    e["detections"] = pooled.dt.size();
    for (auto it = e.begin(); it != e.end(); ++it) p[it.key()] = it.value();
  }
  return p;
}

// The obstacle detectors' accuracy over the dataset: NOD and NOR summed.
json PoolObstacles(const std::vector<json>& rows) {
  json p = {{"sequence", kPooled}};
  double nor = 0, nod = 0;
  bool any = false;
  for (const auto& r : rows) {
    const double a = Num(r, "eval.NOR"), b = Num(r, "eval.NOD");
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    nor += a, nod += b, any = true;
    for (const char* k : {"eval.with_obstacle", "windows"}) {
      const double v = Num(r, k);
      if (std::isfinite(v)) p[k] = (p.contains(k) ? p[k].get<double>() : 0.0) + v;
    }
  }
  if (!any) return json();
  p["eval.NOR"] = nor;
  p["eval.NOD"] = nod;
  p["eval.accuracy"] = nor > 0 ? json(nod / nor) : json(nullptr);
  return p;
}

std::string Cell(const json& v, bool markdown) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (markdown) {
      for (size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
      return s;
    }
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  if (v.is_number_float()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, markdown ? "%.4g" : "%.10g", v.get<double>());
    return buf;
  }
  return v.dump();
}

}  // namespace

Result<MergedTable> MergeResults(const Plan& plan, const BatchView& view) {
  MergedTable t;
  t.columns = {"sequence"};
  std::vector<size_t> done;
  std::map<std::string, std::vector<double>> batch_errors;
  for (size_t i = 0; i < plan.tasks.size(); ++i) {
    const TaskView& v = view.tasks[i];
    const std::string& name = plan.tasks[i].name;
    if (v.state == "failed") {
      t.failed.push_back({{"sequence", name}, {"exit_code", v.exit_code}, {"reason", v.reason}});
      continue;
    }
    if (v.state != "done") {
      t.pending.push_back(name);
      continue;
    }
    done.push_back(i);
    auto j = ReadJsonFile(plan.TaskDir(i) + "/result.json");
    if (!j.ok()) return j.status();
    std::vector<json> parts;
    if (j->contains("methods") && (*j)["methods"].is_array()) parts.assign((*j)["methods"].begin(), (*j)["methods"].end());
    else parts.push_back(*j);
    for (const json& part : parts) {
      json row = {{"sequence", name}};
      Flatten(part, "", &row, &t.columns);
      if (part.contains("batches") && part["batches"].is_array())
        for (const auto& b : part["batches"])
          if (b.contains("error_percent") && b["error_percent"].is_number())
            batch_errors[part.value("method", "")].push_back(b["error_percent"].get<double>());
      t.rows.push_back(std::move(row));
    }
  }
  if (plan.task == "ttc") {
    t.pooled = PoolTtc(t.rows, batch_errors);
  } else if (plan.task == "detect" || plan.task == "eval-coco") {
    auto p = PoolCoco(plan, done);
    if (!p.ok()) return p.status();
    json flat;
    if (!p->is_null()) {
      std::vector<std::string> order;
      Flatten(*p, "", &flat, &order);
      if (plan.task == "detect" && !t.rows.empty()) flat["method"] = t.rows.front().value("method", "");
      t.pooled.push_back(flat);
    }
    json obstacles = PoolObstacles(t.rows);
    if (!obstacles.is_null()) t.pooled.push_back(obstacles);
  }
  for (auto& p : t.pooled)
    for (auto it = p.begin(); it != p.end(); ++it)
      if (std::find(t.columns.begin(), t.columns.end(), it.key()) == t.columns.end()) t.columns.push_back(it.key());
  // The identity and the headline figures first, runtimes last, the rest as they came.
  static const std::vector<std::string> first = {"sequence", "method", "sequences", "estimates", "valid", "compared",
                                                 "e_ttc_percent", "median_error_percent", "p90_error_percent",
                                                 "unestimated", "no_ground_truth"};
  const auto rank = [&](const std::string& c) {
    const auto f = std::find(first.begin(), first.end(), c);
    if (f != first.end()) return static_cast<int>(f - first.begin());
    return c.find("runtime") != std::string::npos ? 1000 : 100;
  };
  std::stable_sort(t.columns.begin(), t.columns.end(),
                   [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  return t;
}

std::string MergedCsv(const MergedTable& t) {
  std::ostringstream s;
  for (size_t c = 0; c < t.columns.size(); ++c) s << (c ? "," : "") << t.columns[c];
  s << ",state,exit_code,reason\n";
  const auto line = [&](const json& row, const std::string& state, const json& code, const std::string& reason) {
    for (size_t c = 0; c < t.columns.size(); ++c) {
      auto it = row.find(t.columns[c]);
      s << (c ? "," : "") << (it == row.end() ? std::string() : Cell(*it, false));
    }
    s << "," << state << "," << Cell(code, false) << "," << Cell(json(reason), false) << "\n";
  };
  for (const auto& r : t.rows) line(r, "done", 0, "");
  for (const auto& r : t.pooled) line(r, "pooled", nullptr, "");
  for (const auto& f : t.failed) line({{"sequence", f["sequence"]}}, "failed", f["exit_code"], f["reason"].get<std::string>());
  for (const auto& p : t.pending) line({{"sequence", p}}, "pending", nullptr, "");
  return s.str();
}

std::string MergedMarkdown(const Plan& plan, const MergedTable& t) {
  std::ostringstream s;
  s << "# Batch: " << plan.Describe() << "\n\n"
    << t.rows.size() << " result rows from " << (plan.tasks.size() - t.failed.size() - t.pending.size()) << " of "
    << plan.tasks.size() << " sequences; " << t.failed.size() << " failed, " << t.pending.size() << " pending.\n\n";
  if (!t.rows.empty()) {
    s << "|";
    for (const auto& c : t.columns) s << " " << c << " |";
    s << "\n|";
    for (size_t c = 0; c < t.columns.size(); ++c) s << "---|";
    s << "\n";
    const auto line = [&](const json& row) {
      s << "|";
      for (const auto& c : t.columns) {
        auto it = row.find(c);
        s << " " << (it == row.end() ? std::string() : Cell(*it, true)) << " |";
      }
      s << "\n";
    };
    for (const auto& r : t.rows) line(r);
    for (const auto& r : t.pooled) line(r);
  }
  if (!t.failed.empty()) {
    s << "\n## Failed\n\n| sequence | exit code | reason |\n|---|---|---|\n";
    for (const auto& f : t.failed)
      s << "| " << Cell(f["sequence"], true) << " | " << Cell(f["exit_code"], true) << " | " << Cell(f["reason"], true) << " |\n";
  }
  if (!t.pending.empty()) {
    s << "\n## Pending\n\n";
    for (const auto& p : t.pending) s << "- " << p << "\n";
  }
  return s.str();
}

json MergedJson(const Plan& plan, const MergedTable& t) {
  return {{"task", plan.task},        {"args", plan.args},           {"manifest", plan.manifest},
          {"columns", t.columns},     {"rows", t.rows},              {"pooled", t.pooled},
          {"failed", t.failed},       {"pending", t.pending},
          {"counts", {{"sequences", plan.tasks.size()}, {"failed", t.failed.size()}, {"pending", t.pending.size()},
                      {"done", plan.tasks.size() - t.failed.size() - t.pending.size()}}}};
}

Result<std::vector<std::string>> WriteMerged(const Plan& plan, const MergedTable& t) {
  const std::vector<std::pair<std::string, std::string>> files = {
      {plan.results + "/merged.csv", MergedCsv(t)},
      {plan.results + "/merged.md", MergedMarkdown(plan, t)},
      {plan.results + "/merged.json", DumpJson(MergedJson(plan, t), 2) + "\n"}};
  std::vector<std::string> paths;
  for (const auto& [path, text] : files) {
    SACCADE_RETURN_IF_ERROR(WriteFileAtomically(path, text));
    paths.push_back(path);
  }
  return paths;
}

}  // namespace saccade::cli::batch
