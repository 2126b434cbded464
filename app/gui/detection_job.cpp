#include "app/gui/detection_job.h"

#include "app/gui/progress_throttle.h"

#include <chrono>
#include <cmath>
#include <opencv2/core.hpp>

#include "engine/detect/epcnet.h"
#include "engine/detect/hog_svm.h"
#include "engine/detect/obstacle_sensors.h"
#include "engine/eval/coco.h"
#include "engine/eval/coco_boxes.h"
#include "engine/eval/detection_metrics.h"
#include "engine/eval/ttc_metrics.h"

namespace saccade::app {

namespace {

detect::ObstacleMethod ObstacleMethodOf(DetectionMethod m) {
  switch (m) {
    case DetectionMethod::kFast: return detect::ObstacleMethod::kFast;
    case DetectionMethod::kFalanga: return detect::ObstacleMethod::kFalanga;
    default: return detect::ObstacleMethod::kMreq;
  }
}

QImage GreyImage(const cv::Mat& m) {
  if (m.empty() || m.type() != CV_8U) return QImage();
  return QImage(m.data, m.cols, m.rows, static_cast<int>(m.step), QImage::Format_Grayscale8).copy();
}

std::vector<QRectF> Rects(const std::vector<detect::ClusterBox>& boxes) {
  std::vector<QRectF> out;
  for (const auto& b : boxes) out.emplace_back(b.x0, b.y0, b.width(), b.height());
  return out;
}

// Paper 001's classifier on the proposals: the RGB frame nearest each window's
// end, the proposals through the rig (plane at 10 m), labelled by the HOG-SVM
// model; per class and IoU threshold against the RGB GT (parked cars as crowd).
Status ClassifyProposals(const Sequence& seq, const std::string& model_path, std::optional<int64_t> frames_shift_us,
                         const std::vector<detect::WindowProposals>& r, const Progress& progress,
                         std::vector<DetectionWindow>* windows, std::vector<ClassMetrics>* metrics) {
  const std::string frames_path = seq.session ? seq.session->source("frames") : std::string();
  if (frames_path.empty() || !seq.rig) return Status::InvalidArgument("the classifier needs a session with RGB frames and a rig");
  auto model = detect::LoadHogSvm(model_path);
  if (!model.ok()) return model.status();
  auto det = detect::MakeHogSvmDetector(std::move(model).value());
  auto frames = io::OpenFrames(frames_path);  // the worker's own decoder: the views read theirs
  if (!frames.ok()) return frames.status();
  detect::EpcnetOptions eo;
  eo.frames_shift_us = frames_shift_us.value_or(FramesShiftUs(seq));
  auto e = detect::RunEpcnet(r, **frames, *seq.rig, *det, eo, progress);
  if (!e.ok()) return e.status();
  for (size_t i = 0; i < e->frame_t_us.size() && i < windows->size(); ++i)
    for (const io::Box& b : e->epcnet)
      if (b.t_us == e->frame_t_us[i]) (*windows)[i].rgb.push_back({QRectF(b.x, b.y, b.w, b.h), QString::fromStdString(b.label), b.score});
  if (seq.gt_boxes.empty()) return Status::Ok();
  const auto data = eval::CocoFromFrames(e->frame_t_us, eval::StaticBoxesAsCrowd(seq.gt_boxes, 2.0), e->epcnet,
                                         {1000, "rgb", false, 0.5});
  eval::CocoParams p;
  p.iou_thrs = DetectionJob::class_thresholds();
  auto low = eval::EvaluateCoco(data, p);
  auto coco = eval::EvaluateCoco(data);
  if (!low.ok()) return low.status();
  if (!coco.ok()) return coco.status();
  for (size_t k = 0; k < low->K; ++k) {
    ClassMetrics m{QString::fromStdString(data.category_names[k]), {}, coco->ApOfCategory(k)};
    for (size_t t = 0; t < low->T; ++t) m.ap_at.push_back(low->ApOfCategoryAtIou(k, t));
    metrics->push_back(std::move(m));
  }
  return Status::Ok();
}

}  // namespace

const std::vector<double>& DetectionJob::class_thresholds() {
  static const std::vector<double> t = {0.1, 0.25, 0.4, 0.5, 0.75};
  return t;
}

const char* DetectionMethodName(DetectionMethod m) {
  switch (m) {
    case DetectionMethod::kDbscan: return "dbscan";
    case DetectionMethod::kMreq: return "mreq";
    case DetectionMethod::kFast: return "fast";
    case DetectionMethod::kFalanga: return "falanga";
  }
  return "?";
}

DetectionJob::DetectionJob(QObject* parent) : QObject(parent) {
  static const int registered = qRegisterMetaType<std::vector<QRectF>>();
  (void)registered;
}

Result<detect::ObstacleSensors*> DetectionJob::SensorsFor(const std::shared_ptr<Sequence>& seq) {
  if (!sensors_ || sensors_->first.lock() != seq) {
    auto s = detect::LoadObstacleSensors(*seq->events, seq->session ? &*seq->session : nullptr, seq->rig ? &*seq->rig : nullptr);
    if (!s.ok()) return s.status();
    sensors_.emplace(seq, std::make_unique<detect::ObstacleSensors>(std::move(s).value()));
  }
  return sensors_->second.get();
}

DetectionJob::~DetectionJob() {
  cancel_ = true;
  join();
}

void DetectionJob::join() {
  if (worker_.joinable()) worker_.join();
}

void DetectionJob::cancel() { cancel_ = true; }

void DetectionJob::run_range(std::shared_ptr<Sequence> seq, DetectionSettings settings, qint64 from_us, qint64 to_us) {
  cancel_ = true;
  join();
  cancel_ = false;
  running_ = true;
  windows_.clear();
  metrics_.clear();
  class_metrics_.clear();
  worker_ = std::thread([this, seq, settings, from_us, to_us] {
    const auto post = [this](auto fn) { handover_.post([this, fn] { fn(this); }); };
    auto throttle = std::make_shared<ProgressThrottle>();
    const Progress progress([this, post, throttle](double f, const std::string&) {
      if (throttle->due(f)) post([f](DetectionJob* j) { emit j->progress(f); });
      return !cancel_.load();
    });
    std::vector<DetectionWindow> windows;
    std::vector<DetectionMetric> metrics;
    std::vector<ClassMetrics> class_metrics;
    Status st;
    const EventSpan events = seq->events->events.span();
    const auto& info = seq->events->info;
    if (settings.method == DetectionMethod::kDbscan) {
      detect::ProposalOptions opt = settings.proposals;
      opt.from_us = from_us, opt.to_us = to_us;
      // With a classifier, the RGB frames take most of the time.
      auto r = detect::RunProposals(events, info.width, info.height, opt,
                                    settings.classifier.empty() ? progress : progress.sub(0.0, 0.3));
      if (!r.ok()) {
        st = r.status();
      } else {
        std::vector<int64_t> ends;
        for (const auto& w : *r) {
          windows.push_back({w.t_us - opt.window_us, w.t_us, Rects(w.boxes), w.cluster_ms, w.events});
          ends.push_back(w.t_us);
        }
        if (!seq->gt_boxes.empty()) {
          const auto data = eval::CocoFromFrames(ends, eval::MovingBoxes(seq->gt_boxes, 2.0), detect::ProposalBoxes(*r),
                                                 {1000, "event", true, 0.5});
          eval::CocoParams p;
          p.iou_thrs = {0.1, 0.25, 0.4, 0.5, 0.75};
          auto low = eval::EvaluateCoco(data, p);
          auto coco = eval::EvaluateCoco(data);
          if (low.ok() && coco.ok()) {
            for (size_t t = 0; t < low->T; ++t)
              metrics.push_back({QString("AP@%1 (moving GT)").arg(p.iou_thrs[t]), low->ApAtIou(t)});
            metrics.push_back({"COCO AP", coco->stats[0]});
            metrics.push_back({"COCO AR100", coco->stats[8]});
          }
        }
        if (!settings.classifier.empty() && !cancel_)
          st = ClassifyProposals(*seq, settings.classifier, settings.frames_shift_us, *r, progress.sub(0.3, 1.0), &windows, &class_metrics);
      }
    } else {
      auto sensors = SensorsFor(seq);
      if (!sensors.ok()) {
        st = sensors.status();
      } else {
        detect::ObstacleParams p = settings.obstacle;
        p.method = ObstacleMethodOf(settings.method);
        detect::ObstacleInputs in = (*sensors)->Inputs(events);
        in.from_us = from_us, in.to_us = to_us;
        in.keep_images = !seq->gt_boxes.empty();
        auto r = detect::RunObstacleDetector(in, p, progress);
        if (!r.ok()) {
          st = r.status();
        } else {
          for (const auto& w : *r) {
            DetectionWindow d{w.t0_us, w.t1_us, {}, w.total_ms, w.events};
            if (w.box) d.boxes.push_back(QRectF(w.box->x, w.box->y, w.box->width, w.box->height));
            windows.push_back(std::move(d));
          }
          if (!seq->gt_boxes.empty()) {
            const eval::ObstacleScore s = eval::ScoreObstacleWindows(*r, seq->gt_boxes);
            metrics.push_back({"accuracy NOD/NOR", s.accuracy});
            metrics.push_back({"NOD", static_cast<double>(s.nod)});
            metrics.push_back({"NOR", static_cast<double>(s.nor)});
            metrics.push_back({"mean relative contrast", s.chi_mean});
            metrics.push_back({"false alarms", static_cast<double>(s.false_alarms)});
            for (size_t i = 0; i < r->size(); ++i) windows[i].chi = s.chi_per_window[i];
          }
        }
      }
    }
    std::vector<double> ms;
    for (const auto& w : windows) ms.push_back(w.ms);
    if (!ms.empty()) {
      const eval::RuntimeStats rt = eval::RuntimeStatsOf(ms);
      metrics.push_back({"ms per window (mean)", rt.mean_ms});
      metrics.push_back({"ms per window (max)", rt.max_ms});
    }
    const bool ok = st.ok();
    const QString message = ok ? QString("%1: %2 windows").arg(DetectionMethodName(settings.method)).arg(windows.size())
                               : QString::fromStdString(st.message());
    struct Outcome {
      std::vector<DetectionWindow> windows;
      std::vector<DetectionMetric> metrics;
      std::vector<ClassMetrics> class_metrics;
    };
    auto result = std::make_shared<Outcome>(Outcome{std::move(windows), std::move(metrics), std::move(class_metrics)});
    post([result, ok, message](DetectionJob* j) {
      j->windows_ = std::move(result->windows);
      j->metrics_ = std::move(result->metrics);
      j->class_metrics_ = std::move(result->class_metrics);
      j->running_ = false;
      emit j->finished(ok, message);
    });
  });
}

void DetectionJob::run_at(std::shared_ptr<Sequence> seq, DetectionSettings settings, qint64 t_us) {
  if (running_) return;
  join();
  cancel_ = false;
  worker_ = std::thread([this, seq, settings, t_us] {
    std::vector<QRectF> boxes;
    QImage image;
    QString summary;
    const auto& info = seq->events->info;
    const auto t0 = std::chrono::steady_clock::now();
    if (settings.method == DetectionMethod::kDbscan) {
      detect::EventClusterer clusterer(info.width, info.height);
      const EventSpan win = seq->events->events.slice(t_us - settings.proposals.window_us, t_us);
      boxes = Rects(clusterer.Run(win, settings.proposals.cluster));
      summary = QString("%1 clusters in %2 events").arg(boxes.size()).arg(win.size());
    } else {
      auto sensors = SensorsFor(seq);
      if (!sensors.ok()) {
        summary = QString::fromStdString(sensors.status().message());
      } else {
        detect::ObstacleParams p = settings.obstacle;
        p.method = ObstacleMethodOf(settings.method);
        p.adaptive = false;  // one window of the set length, ending at the playhead
        detect::ObstacleInputs in = (*sensors)->Inputs(seq->events->events.span());
        in.from_us = t_us - p.fixed_window_us, in.to_us = t_us;
        in.keep_images = true;
        auto r = detect::RunObstacleDetector(in, p);
        if (!r.ok() || r->empty()) {
          summary = r.ok() ? QString("no events") : QString::fromStdString(r.status().message());
        } else {
          const auto& w = r->front();
          if (w.box) boxes.push_back(QRectF(w.box->x, w.box->y, w.box->width, w.box->height));
          image = GreyImage(w.image);
          summary = w.ran ? (w.box ? QString("obstacle in %1 events").arg(w.events) : QString("no obstacle"))
                          : QString("too few events (%1)").arg(w.events);
        }
      }
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    summary += QString(", %1 ms").arg(ms, 0, 'f', 2);
    handover_.post([this, t_us, boxes, image, summary] { emit playhead_result(t_us, boxes, image, summary); });
  });
}

}  // namespace saccade::app
