#include "app/gui/ttc_job.h"

#include "app/gui/progress_throttle.h"

#include <algorithm>
#include <cmath>

#include "engine/motion/contrast.h"

namespace saccade::app {

TtcJob::TtcJob(QObject* parent) : QObject(parent) {}

TtcJob::~TtcJob() {
  cancel_ = true;
  join();
}

void TtcJob::join() {
  if (worker_.joinable()) worker_.join();
}

void TtcJob::cancel() { cancel_ = true; }

Result<ttc::TtcInputs> TtcJob::Inputs(const std::shared_ptr<Sequence>& seq, const ttc::TargetChoice& target,
                                      bool with_frames, std::optional<qint64> frames_shift_us) {
  const auto same_box = [](const std::optional<ttc::Rect>& a, const std::optional<ttc::Rect>& b) {
    return a.has_value() == b.has_value() &&
           (!a || (a->x0 == b->x0 && a->y0 == b->y0 && a->x1 == b->x1 && a->y1 == b->y1));
  };
  const bool hit = cache_ && cache_->seq.lock() == seq && same_box(cache_->target.fixed_box, target.fixed_box) &&
                   cache_->target.track_id == target.track_id && (!with_frames || cache_->frames);
  if (!hit) {
    CachedInputs c;
    auto in = ttc::TtcInputsFromSequence(*seq, target, with_frames, &c.frames);
    if (!in.ok()) return in.status();
    c.seq = seq;
    c.target = target;
    c.inputs = std::move(in).value();
    cache_ = std::move(c);
  }
  ttc::TtcInputs in = cache_->inputs;
  in.events = seq->events->events.span();  // a live recording has grown since the inputs were made
  if (frames_shift_us) in.frames_shift_us = *frames_shift_us;
  return in;
}

const std::vector<ttc::TtcEstimate>& TtcJob::estimates(const QString& method) const {
  static const std::vector<ttc::TtcEstimate> none;
  for (const auto& r : results_)
    if (r.first == method) return r.second;
  return none;
}

QString RunEstimateAt(const QString& method, const std::vector<ttc::TtcEstimate>& estimates, qint64 t_us,
                      qint64 max_age_us) {
  const auto it = std::upper_bound(estimates.begin(), estimates.end(), t_us,
                                   [](qint64 t, const ttc::TtcEstimate& e) { return t < e.t_us; });
  if (it == estimates.begin()) return QString();
  const ttc::TtcEstimate& e = *std::prev(it);
  if (t_us - e.t_us > max_age_us) return QString();
  const QString head = QString("%1 at %2 s: ").arg(method).arg(e.t_us * 1e-6, 0, 'f', 3);
  if (!e.valid) return head + "no estimate: " + QString::fromStdString(e.reason);
  if (e.a.z() <= 0) return head + QString("divergence %1 /s, no TTC").arg(e.a.z(), 0, 'f', 4);
  return head + QString("TTC %1 s").arg(e.ttc_s, 0, 'f', 2);
}

QString PlayheadEstimateText(const ttc::TtcEstimate& e) {
  const QString counts = QString("%1 events, %2 ms").arg(e.n_events).arg(e.runtime_ms, 0, 'f', 1);
  if (!e.valid) return QString("No estimate: %1\n%2").arg(QString::fromStdString(e.reason), counts);
  const QString init = e.init.empty() ? QString() : QString(", CMax from %1").arg(QString::fromStdString(e.init));
  const QString foe = !e.has_foe ? QString("no FoE: the method estimates the scale change only")
                      : e.a.z() != 0
                          ? QString("FoE %1, %2").arg(e.a.x() / e.a.z(), 0, 'f', 3).arg(e.a.y() / e.a.z(), 0, 'f', 3)
                          : QString("FoE -, -");
  const QString motion = QString("a_z %1 /s, %2%3").arg(e.a.z(), 0, 'f', 4).arg(foe, init);
  if (e.a.z() <= 0) return QString("No TTC: no expansion (%1)\n%2").arg(motion, counts);
  return QString("TTC %1 s  (%2)\n%3").arg(e.ttc_s, 0, 'f', 3).arg(motion, counts);
}

QImage IweImage(const cv::Mat& iwe) {
  if (iwe.empty()) return QImage();
  std::vector<double> v(iwe.begin<double>(), iwe.end<double>());
  const size_t k = std::min(v.size() - 1, v.size() * 995 / 1000);
  std::nth_element(v.begin(), v.begin() + static_cast<ptrdiff_t>(k), v.end());
  const double top = std::max(1e-9, v[k]);
  QImage img(iwe.cols, iwe.rows, QImage::Format_Grayscale8);
  for (int y = 0; y < iwe.rows; ++y) {
    uchar* row = img.scanLine(y);
    const double* src = iwe.ptr<double>(y);
    for (int x = 0; x < iwe.cols; ++x) row[x] = static_cast<uchar>(std::clamp(255.0 * src[x] / top, 0.0, 255.0));
  }
  return img;
}

void TtcJob::run_range(std::shared_ptr<Sequence> seq, ttc::TargetChoice target, ttc::TtcRunOptions options,
                       std::vector<ttc::TtcMethod> methods, qint64 from_us, qint64 to_us,
                       std::optional<qint64> frames_shift_us) {
  cancel_ = true;
  join();
  cancel_ = false;
  running_ = true;
  table_.clear();
  results_.clear();
  worker_ = std::thread([this, seq, target, options, methods, from_us, to_us, frames_shift_us] {
    const auto post = [this](auto fn) { handover_.post([this, fn] { fn(this); }); };
    io::TtcSeries gt{seq->gt_ttc_t_us, seq->gt_ttc_s};
    QString error;
    for (size_t mi = 0; mi < methods.size() && !cancel_; ++mi) {
      const ttc::TtcMethod m = methods[mi];
      const QString name = ttc::TtcMethodName(m);
      auto in = Inputs(seq, target, m == ttc::TtcMethod::kRgb, frames_shift_us);
      if (!in.ok()) {
        if (methods.size() == 1) error = QString::fromStdString(in.status().message());
        continue;  // in a comparison, a method the sequence cannot feed is left out
      }
      ttc::TtcRunOptions o = options;
      o.method = m;
      ttc::TtcRunner runner(std::move(in).value(), o);
      const double share = 1.0 / static_cast<double>(methods.size());
      auto throttle = std::make_shared<ProgressThrottle>();
      Progress progress([this, post, name, mi, share, throttle](double f, const std::string&) {
        const double total = (static_cast<double>(mi) + f) * share;
        if (throttle->due(f)) post([total, name](TtcJob* j) { emit j->progress(total, name); });
        return !cancel_.load();
      });
      auto r = runner.Run(from_us, to_us, progress, [post, name](const ttc::TtcEstimate& e) {
        post([name, e](TtcJob* j) { emit j->estimated(name, e.t_us, e.ttc_s, e.iwe_contrast, e.valid); });
      });
      if (!r.ok()) {
        error = QString::fromStdString(r.status().message());
        break;
      }
      auto row = ttc::Summarize(name.toStdString(), *r, gt);
      auto estimates = std::move(r).value();
      post([name, row, estimates](TtcJob* j) {
        j->table_.push_back(row);
        j->results_.emplace_back(name, estimates);
      });
    }
    const bool ok = error.isEmpty() && !cancel_;
    if (error.isEmpty() && cancel_) error = "cancelled";
    post([this, ok, error](TtcJob* j) {
      running_ = false;
      emit j->finished(ok, error);
    });
  });
}

void TtcJob::run_at(std::shared_ptr<Sequence> seq, ttc::TargetChoice target, ttc::TtcRunOptions options, qint64 t_us,
                    std::optional<qint64> frames_shift_us, bool images) {
  if (running_) return;
  join();
  cancel_ = false;
  running_ = true;
  worker_ = std::thread([this, seq, target, options, t_us, frames_shift_us, images] {
    const auto post = [this](auto fn) { handover_.post([this, fn] { fn(this); }); };
    QString text, label;
    QImage before, after;
    const double nan = std::nan("");
    QPointF foe_ev(nan, nan), foe_rgb(nan, nan);
    QRectF region;
    QVector<double> a;
    double ttc_s = nan, contrast = nan;
    bool valid = false;
    auto in = Inputs(seq, target, options.method == ttc::TtcMethod::kRgb, frames_shift_us);
    if (!in.ok()) {
      text = QString::fromStdString(in.status().message());
    } else {
      ttc::TtcRunner runner(std::move(in).value(), options);
      motion::WindowEvents w;
      motion::PixelRoi roi;
      std::string why;
      const auto e = runner.EstimateWindow(t_us, &w, &roi, &why);
      if (!e) {
        text = "No estimate at this time: " + QString::fromStdString(why) + ".";
      } else {
        text = PlayheadEstimateText(*e);
        valid = e->valid;
        ttc_s = e->ttc_s;
        contrast = e->iwe_contrast;
        if (images && w.size() > 0 && !roi.empty()) {
          motion::ContrastFunction fn(w, {motion::WarpKind::kTimeVariantAffine}, roi);
          const double zero[3] = {0, 0, 0};
          before = IweImage(fn.Iwe(zero));
          if (e->valid) after = IweImage(fn.Iwe(e->a.data()));  // no warp without an estimate
          region = QRectF(roi.x0, roi.y0, roi.width(), roi.height());
        }
        label = e->valid && e->a.z() > 0 ? QString("TTC %1 s").arg(e->ttc_s, 0, 'f', 2) : QString("no TTC");
        if (e->valid && e->has_foe && e->a.allFinite()) a = {e->a.x(), e->a.y(), e->a.z()};
        if (e->valid && e->has_foe && std::fabs(e->a.z()) > 1e-9) {
          const double fx = e->a.x() / e->a.z(), fy = e->a.y() / e->a.z();
          const motion::PixelFrame& f = w.frame;
          foe_ev = QPointF(f.fx * fx + f.cx, f.fy * fy + f.cy);
          if (seq->rig) {
            // A direction: only the rotation between the cameras moves it.
            const Eigen::Vector3d d = seq->rig->rgb_from_event.rotation * Eigen::Vector3d(fx, fy, 1.0);
            if (const auto px = seq->rig->rgb_camera.project(d * 1e3)) foe_rgb = QPointF(px->x(), px->y());
          }
        }
      }
    }
    post([this, t_us, text, before, after, foe_ev, foe_rgb, region, label, a, ttc_s, contrast, valid](TtcJob* j) {
      running_ = false;
      emit j->playhead_result(t_us, text, before, after, foe_ev, foe_rgb, region, label, a);
      emit j->playhead_estimate(t_us, ttc_s, contrast, valid);
    });
  });
}

}  // namespace saccade::app
