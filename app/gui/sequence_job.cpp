#include "app/gui/sequence_job.h"

#include "app/gui/progress_throttle.h"

#include "engine/core/log.h"
#include "engine/io/native_cache.h"
#include "engine/sim/scenario.h"

namespace saccade::app {

namespace {
// Bump when the built-in demo's parameters change, so old caches are not reused.
constexpr int kDemoRevision = 1;

sim::ScenarioParams DemoParams() {
  // Short and small enough to be ready in seconds on first start.
  sim::ScenarioParams p;
  p.seed = 1;
  p.duration_s = 3.0;
  p.options["scale"] = "0.35";
  return p;
}
}  // namespace

SequenceJob::SequenceJob(QObject* parent) : QObject(parent) {
  qRegisterMetaType<std::shared_ptr<saccade::Sequence>>("std::shared_ptr<saccade::Sequence>");
}

SequenceJob::~SequenceJob() {
  cancel();
  if (worker_.joinable()) worker_.join();
}

QString SequenceJob::DemoFolder(const QString& scenario) {
  return QString::fromStdString(io::DefaultCacheDir()) + "/demo/" + scenario + "-r" + QString::number(kDemoRevision);
}

void SequenceJob::cancel() { cancel_ = true; }

void SequenceJob::start(const QString& path, const QString& demo, bool allow_outside_paths, const io::ReadOptions& read) {
  if (worker_.joinable()) {
    cancel_ = true;
    worker_.join();
  }
  cancel_ = false;
  running_ = true;
  const std::string p = path.toStdString(), scenario = demo.toStdString();
  const std::string folder = DemoFolder(demo).toStdString();
  worker_ = std::thread([this, p, scenario, folder, allow_outside_paths, read] {
    auto throttle = std::make_shared<ProgressThrottle>();
    const auto report = [this, throttle](double f, const std::string& stage) {
      if (throttle->due(f)) {
        const QString s = QString::fromStdString(stage);
        handover_.post([this, f, s] { emit progress(f, s); });
      }
      return !cancel_.load();
    };
    std::string target = p;
    Status st;
    if (target.empty()) {
      // Generated on first use; GenerateOnce reuses a complete earlier one.
      target = folder + "/session.saccade";
      const sim::Scenario* s = sim::FindScenario(scenario);
      if (!s) st = Status::InvalidArgument("no demo scenario '" + scenario + "'");
      else st = sim::GenerateOnce(*s, DemoParams(), folder, Progress(report).sub(0, 0.9));
    }
    std::shared_ptr<Sequence> seq;
    if (st.ok()) {
      io::OpenOptions o;
      o.allow_outside_paths = allow_outside_paths;
      o.read = read;
      auto r = LoadSequence(target, o, Progress(report).sub(0.9, 1.0));
      if (r.ok()) seq = std::shared_ptr<Sequence>(std::move(r).value());
      else st = r.status();
    }
    running_ = false;
    if (seq) {
      handover_.post([this, seq] { emit loaded(seq); });
    } else {
      const QString msg = QString::fromStdString(st.message());
      handover_.post([this, msg] { emit failed(msg); });
    }
  });
}

}  // namespace saccade::app
