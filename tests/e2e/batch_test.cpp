// saccade-cli batch end to end: local runs, per-task failures, reruns, the
// merged table, and the same batch on a real one-node Slurm cluster started
// (and stopped) by the test.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/support/run_process.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::RunProcess;

const std::string kCli = SACCADE_CLI_PATH;
const std::vector<std::string> kTtcArgs = {"--method", "all", "--window-us", "100000", "--step-us", "50000"};

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

json ReadJson(const std::string& path) { return json::parse(Slurp(path)); }

test::ProcessResult Cli(std::vector<std::string> args) {
  args.insert(args.begin(), kCli);
  return RunProcess(args);
}

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Six short generated sequences of two scenarios and several seeds, made once.
class BatchTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = test::ScratchDir("batch_test");
    dataset_ = root_ + "/dataset";
    const std::vector<std::vector<std::string>> demos = {
        {"slider", "slider-500", "1", "speed_mm_s=500"},   {"slider", "slider-750", "2", "speed_mm_s=750"},
        {"slider", "slider-1000", "3", "speed_mm_s=1000"}, {"slider", "slider-750b", "4", "speed_mm_s=750"},
        {"drone-obstacle", "drone-1", "1", ""},             {"drone-obstacle", "drone-2", "2", ""}};
    for (const auto& d : demos) {
      std::vector<std::string> a = {"demo", d[0], "-o", dataset_ + "/" + d[1], "--seed", d[2]};
      a = d[0] == "slider" ? Concat(a, {"--option", "travel_m=0.4", "--option", d[3]}) : Concat(a, {"--duration-s", "0.6"});
      const auto r = Cli(a);
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }
  static std::string root_, dataset_;
};
std::string BatchTest::root_, BatchTest::dataset_;

// The merged CSV without its runtime columns (which differ run to run).
std::string WithoutRuntimes(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) cells.push_back(cell), cell.clear();
      else cell += c;
    }
    cells.push_back(cell);
    if (header) {
      for (const auto& c : cells) keep.push_back(c.find("runtime") == std::string::npos);
      header = false;
    }
    for (size_t i = 0; i < cells.size(); ++i)
      if (i < keep.size() && keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

TEST_F(BatchTest, LocalRunMergesPoolsAndSkipsFinishedTasksOnRerun) {
  const std::string results = root_ + "/local";
  auto r = Cli(Concat({"batch", "run", dataset_, "--task", "ttc", "-o", results, "--jobs", "2", "--"}, kTtcArgs));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("6 tasks, 6 done, 0 failed"), std::string::npos) << r.out;

  r = Cli({"batch", "status", results, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json status = json::parse(r.out);
  EXPECT_EQ(status["counts"]["done"], 6);
  EXPECT_EQ(status["counts"]["failed"], 0);

  r = Cli({"batch", "merge", results});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json merged = ReadJson(results + "/merged.json");
  ASSERT_EQ(merged["rows"].size(), 36u);  // 6 sequences x 6 methods
  ASSERT_EQ(merged["pooled"].size(), 6u);
  // Pooled e_TTC is the mean over every compared estimate of every sequence.
  for (const auto& p : merged["pooled"]) {
    double weighted = 0, n = 0, estimates = 0;
    for (const auto& row : merged["rows"]) {
      if (row["method"] != p["method"]) continue;
      estimates += row["estimates"].get<double>();
      if (row["e_ttc_percent"].is_number()) {
        weighted += row["e_ttc_percent"].get<double>() * row["compared"].get<double>();
        n += row["compared"].get<double>();
      }
    }
    EXPECT_EQ(p["estimates"].get<double>(), estimates) << p.dump();
    ASSERT_GT(n, 0) << p.dump();
    EXPECT_NEAR(p["e_ttc_percent"].get<double>(), weighted / n, 1e-9) << p.dump();
  }
  // The single command's own answer for one sequence is the merged row.
  r = Cli(Concat({"ttc", dataset_ + "/slider-750/session.saccade", "--json"}, kTtcArgs));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json single = json::parse(r.out);
  for (const auto& row : merged["rows"]) {
    if (row["sequence"] == "slider-750" && row["method"] == "ettc-cmax") {
      EXPECT_EQ(row["e_ttc_percent"], single["methods"][1]["e_ttc_percent"]);
    }
  }
  EXPECT_NE(Slurp(results + "/merged.md").find("| (pooled) | ettc |"), std::string::npos);
  EXPECT_NE(Slurp(results + "/merged.csv").find("sequence,method,sequences,estimates,valid,compared,e_ttc_percent"),
            std::string::npos);

  const std::string before = Slurp(results + "/tasks/drone-1/status.json");
  r = Cli(Concat({"batch", "run", dataset_, "--task", "ttc", "-o", results, "--"}, kTtcArgs));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("6 of 6 tasks already done"), std::string::npos) << r.out;
  EXPECT_EQ(Slurp(results + "/tasks/drone-1/status.json"), before);

  // Another task into the same folder is refused; a typo fails before anything runs.
  r = Cli({"batch", "run", dataset_, "--task", "ttc", "-o", results, "--", "--method", "ettc"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("holds the batch 'ttc --method all"), std::string::npos) << r.err;
  r = Cli({"batch", "run", dataset_, "--task", "ttc", "-o", root_ + "/typo", "--", "--methd", "ettc"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--methd"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(root_ + "/typo/batch.json"));
  r = Cli({"batch", "run", dataset_, "--task", "tcc", "-o", root_ + "/typo"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("'tcc' is not one of ttc"), std::string::npos) << r.err;
}

TEST_F(BatchTest, BadManifestEntriesFailAloneWithTheirReasons) {
  const std::string dir = root_ + "/bad";
  fs::create_directories(dir);
  std::ofstream(dir + "/broken.raw") << "% evt 2.0\n% format EVT2;height=720;width=1280\n% end\n" << std::string(7, 'x');
  std::ofstream(dir + "/manifest.csv") << "path,name,box,options\n"
                                       << dataset_ << "/slider-500/session.saccade,good,,\n"
                                       << "missing/session.saccade,missing,,\n"
                                       << dataset_ << "/slider-750/session.saccade,badbox,\"1,2,3\",\n"
                                       << dataset_ << "/slider-750/session.saccade,badopt,,--frobnicate\n"
                                       << "broken.raw,broken,\"0,0,100,100\",--size 1280x720\n";
  const std::string results = dir + "/results";
  auto r = Cli({"batch", "run", dir + "/manifest.csv", "--task", "ttc", "-o", results, "--", "--method", "scaling"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  r = Cli({"batch", "status", results, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json s = json::parse(r.out);
  std::map<std::string, json> by;
  for (const auto& t : s["tasks"]) by[t["sequence"]] = t;
  EXPECT_EQ(by["good"]["state"], "done");
  EXPECT_EQ(by["missing"]["state"], "failed");
  EXPECT_EQ(by["missing"]["exit_code"], 3);
  EXPECT_NE(by["missing"]["reason"].get<std::string>().find("manifest.csv line 3"), std::string::npos);
  EXPECT_NE(by["missing"]["reason"].get<std::string>().find("does not exist"), std::string::npos);
  EXPECT_NE(by["badbox"]["reason"].get<std::string>().find("box '1,2,3' is not x0,y0,x1,y1"), std::string::npos);
  EXPECT_EQ(by["badopt"]["exit_code"], 2);
  EXPECT_NE(by["badopt"]["reason"].get<std::string>().find("--frobnicate"), std::string::npos);
  EXPECT_EQ(by["broken"]["state"], "failed");
  EXPECT_EQ(by["broken"]["exit_code"], 3);
  EXPECT_NE(by["broken"]["reason"].get<std::string>().find("broken.raw"), std::string::npos) << by["broken"].dump();
  EXPECT_TRUE(fs::exists(results + "/tasks/broken/log.txt"));

  r = Cli({"batch", "merge", results});
  EXPECT_EQ(r.exit_code, 1);  // a table with failures is not a complete result
  const json merged = ReadJson(results + "/merged.json");
  EXPECT_EQ(merged["rows"].size(), 1u);
  EXPECT_EQ(merged["failed"].size(), 4u);
  EXPECT_NE(Slurp(results + "/merged.md").find("## Failed"), std::string::npos);
}

TEST_F(BatchTest, YamlManifestOverridesAndDryRunScript) {
  const std::string dir = root_ + "/yaml";
  fs::create_directories(dir);
  std::ofstream(dir + "/list.yaml") << "sequences:\n"
                                    << "  - " << dataset_ << "/slider-500/session.saccade\n"
                                    << "  - path: " << dataset_ << "/slider-1000/session.saccade\n"
                                    << "    name: fast\n"
                                    << "    from: 100000\n"
                                    << "    options: [--ttc-max, '30']\n";
  auto r = Cli({"batch", "submit", dir + "/list.yaml", "--task", "ttc", "-o", dir + "/results", "--slurm", "--dry-run",
                "--partition", "gpu", "--time", "00:10:00", "--array-max", "3", "--", "--method", "ettc"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("#SBATCH --array=0-1%3\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("#SBATCH --partition=gpu\n"), std::string::npos);
  EXPECT_NE(r.out.find("#SBATCH --time=00:10:00\n"), std::string::npos);
  EXPECT_NE(r.out.find("#SBATCH --mem=1024M\n"), std::string::npos);
  EXPECT_NE(r.out.find("batch run-one '" + dir + "/results' --index \"$SLURM_ARRAY_TASK_ID\""), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/results"));  // a dry run writes nothing

  r = Cli({"batch", "run", dir + "/list.yaml", "--task", "ttc", "-o", dir + "/results", "--", "--method", "ettc"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json plan = ReadJson(dir + "/results/batch.json");
  ASSERT_EQ(plan["tasks"].size(), 2u);
  EXPECT_EQ(plan["tasks"][1]["name"], "fast");
  const auto argv = plan["tasks"][1]["argv"].get<std::vector<std::string>>();
  const std::string joined = [&] {
    std::string s;
    for (const auto& a : argv) s += a + " ";
    return s;
  }();
  EXPECT_NE(joined.find("--method ettc --from 100000 --ttc-max 30 --json"), std::string::npos) << joined;
}

TEST_F(BatchTest, ConvertRenderAndEvalCocoTasksRecordTheirOutputs) {
  const std::string dir = root_ + "/outputs";
  fs::create_directories(dir);
  std::ofstream(dir + "/two.csv") << "path,name\n"
                                  << dataset_ << "/slider-500/session.saccade,a\n"
                                  << dataset_ << "/drone-1/session.saccade,b\n";
  auto r = Cli({"batch", "run", dir + "/two.csv", "--task", "convert", "--output-ext", "h5", "-o", dir + "/convert"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* name : {"a", "b"}) {
    const json res = ReadJson(dir + "/convert/tasks/" + name + "/result.json");
    const std::string out = res["output"];
    EXPECT_EQ(out, dir + "/convert/tasks/" + name + "/" + name + ".h5");
    ASSERT_TRUE(fs::exists(out));
    EXPECT_EQ(res["bytes"].get<uintmax_t>(), fs::file_size(out));
  }
  r = Cli({"batch", "run", dir + "/two.csv", "--task", "convert", "-o", dir + "/convert2"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--output-ext"), std::string::npos) << r.err;

  r = Cli({"batch", "run", dir + "/two.csv", "--task", "render", "-o", dir + "/render", "--", "--window-us", "20000"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_GT(fs::file_size(dir + "/render/tasks/a/render.png"), 1000u);

  // Ground truth evaluated against itself, per sequence and pooled: every box found.
  const std::string gt_a = dataset_ + "/slider-500/gt/boxes.csv", gt_b = dataset_ + "/slider-750/gt/boxes.csv";
  std::ofstream(dir + "/eval.yaml") << "- {path: " << gt_a << ", gt: " << gt_a << ", name: a}\n"
                                    << "- {path: " << gt_b << ", gt: " << gt_b << ", name: b}\n";
  r = Cli({"batch", "run", dir + "/eval.yaml", "--task", "eval-coco", "-o", dir + "/eval", "--", "--camera", "event",
                "--time-tol-us", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  ASSERT_EQ(Cli({"batch", "merge", dir + "/eval"}).exit_code, 0);
  const json merged = ReadJson(dir + "/eval/merged.json");
  ASSERT_EQ(merged["rows"].size(), 2u);
  ASSERT_EQ(merged["pooled"].size(), 1u);
  const json& pooled = merged["pooled"][0];
  EXPECT_EQ(pooled["images"].get<int>(), merged["rows"][0]["images"].get<int>() + merged["rows"][1]["images"].get<int>());
  EXPECT_EQ(pooled["gt_boxes"].get<int>(),
            merged["rows"][0]["gt_boxes"].get<int>() + merged["rows"][1]["gt_boxes"].get<int>());
  EXPECT_EQ(pooled["AR100"], 1.0);
  EXPECT_GT(pooled["AP"].get<double>(), 0.99);
}

// ---- a real Slurm ----------------------------------------------------------

class SlurmCluster {
 public:
  explicit SlurmCluster(std::string dir) : dir_(std::move(dir)) {}
  ~SlurmCluster() { Stop(); }
  // 0 up, 77 this machine cannot run it, else a failure (message in `why`).
  int Start(std::string* why) {
    const auto r = RunProcess({Script(), "start", dir_});
    started_ = true;
    *why = r.err;
    if (r.exit_code == 0) setenv("SLURM_CONF", (dir_ + "/slurm.conf").c_str(), 1);
    return r.exit_code;
  }
  void Stop() {
    if (!started_) return;
    RunProcess({Script(), "stop", dir_});
    started_ = false;
  }
  const std::string& dir() const { return dir_; }

 private:
  static std::string Script() { return std::string(std::getenv("SACCADE_SOURCE_DIR")) + "/tests/support/slurm_cluster.sh"; }
  std::string dir_;
  bool started_ = false;
};

// Waits until squeue lists nothing of the job (at most two minutes).
bool WaitForJob(const std::string& job) {
  for (int i = 0; i < 600; ++i) {
    const auto q = RunProcess({"/usr/bin/squeue", "-h", "-j", job, "-o", "%i"});
    if (q.exit_code == 0 && q.out.find_first_not_of(" \n") == std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

std::string JobId(const std::string& submit_out) {
  const std::string key = "submitted job ";
  const auto p = submit_out.find(key);
  if (p == std::string::npos) return "";
  return submit_out.substr(p + key.size(), submit_out.find(':', p) - p - key.size());
}

TEST_F(BatchTest, SlurmArrayEqualsLocalRunAndResumeRerunsOnlyTheKilledTask) {
  SlurmCluster cluster(root_ + "/slurm-cluster");
  std::string why;
  const int up = cluster.Start(&why);
  if (up == 77) {
    if (std::getenv("CI")) FAIL() << "CI has Slurm and munge (scripts/setup-deps): " << why;
    GTEST_SKIP() << "no one-node Slurm here: " << why;
  }
  ASSERT_EQ(up, 0) << why;

  const std::string local = root_ + "/slurm-local", slurm = root_ + "/slurm-run";
  auto r = Cli(Concat({"batch", "run", dataset_, "--task", "ttc", "-o", local, "--"}, kTtcArgs));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  ASSERT_EQ(Cli({"batch", "merge", local}).exit_code, 0);

  r = Cli(Concat({"batch", "submit", dataset_, "--task", "ttc", "-o", slurm, "--slurm", "--array-max", "2", "--"}, kTtcArgs));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string job = JobId(r.out);
  ASSERT_FALSE(job.empty()) << r.out;
  ASSERT_TRUE(WaitForJob(job));
  r = Cli({"batch", "merge", slurm});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(WithoutRuntimes(Slurp(slurm + "/merged.csv")), WithoutRuntimes(Slurp(local + "/merged.csv")));
  EXPECT_TRUE(fs::exists(slurm + "/slurm/" + job + "_0.out"));

  // A second submission, one task at a time; its last task is cancelled before it starts.
  const std::string second = root_ + "/slurm-killed";
  r = Cli(Concat({"batch", "submit", dataset_, "--task", "ttc", "-o", second, "--slurm", "--array-max", "1", "--"}, kTtcArgs));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string job2 = JobId(r.out);
  ASSERT_EQ(RunProcess({"/usr/bin/scancel", job2 + "_5"}).exit_code, 0);
  ASSERT_TRUE(WaitForJob(job2));
  r = Cli({"batch", "status", second, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json s = json::parse(r.out);
  EXPECT_EQ(s["counts"]["done"], 5) << r.out;
  EXPECT_EQ(s["counts"]["failed"], 1) << r.out;
  EXPECT_EQ(s["tasks"][5]["state"], "failed");
  EXPECT_NE(s["tasks"][5]["reason"].get<std::string>().find("ended without a result"), std::string::npos);
  r = Cli({"batch", "merge", second});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(ReadJson(second + "/merged.json")["failed"].size(), 1u);

  std::vector<std::string> before;
  for (int i = 0; i < 5; ++i) before.push_back(Slurp(second + "/tasks/" + s["tasks"][i]["sequence"].get<std::string>() + "/status.json"));
  r = Cli({"batch", "submit", "--resume", "-o", second, "--slurm"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("1 array tasks (5)"), std::string::npos) << r.out;
  ASSERT_TRUE(WaitForJob(JobId(r.out)));
  r = Cli({"batch", "status", second, "--json"});
  s = json::parse(r.out);
  EXPECT_EQ(s["counts"]["done"], 6) << r.out;
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(Slurp(second + "/tasks/" + s["tasks"][i]["sequence"].get<std::string>() + "/status.json"), before[i]);
  ASSERT_EQ(Cli({"batch", "merge", second}).exit_code, 0);
  EXPECT_EQ(WithoutRuntimes(Slurp(second + "/merged.csv")), WithoutRuntimes(Slurp(local + "/merged.csv")));

  cluster.Stop();
  const auto ps = RunProcess({"/usr/bin/pgrep", "-f", cluster.dir()});
  EXPECT_NE(ps.exit_code, 0) << "left running: " << ps.out;
}

}  // namespace
}  // namespace saccade
