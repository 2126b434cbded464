// TtcJob: runs TTC pipelines on a worker thread: over a range (one method or
// several in turn, each estimate sent to the GUI as it is made) or once for the
// window ending at the playhead (with its IWE before and after warping).
#pragma once

#include <QImage>
#include <QPointF>
#include <QRectF>
#include <QObject>
#include <QString>
#include <QVector>
#include <atomic>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "app/gui/gui_handover.h"
#include "engine/session/sequence.h"
#include "engine/ttc/ablation.h"
#include "engine/ttc/ttc_inputs.h"

namespace saccade::app {

class TtcJob : public QObject {
  Q_OBJECT
 public:
  explicit TtcJob(QObject* parent = nullptr);
  ~TtcJob() override;  // cancels and joins

  // Runs each method over [from_us, to_us] with `options` (its method is replaced).
  // frames_shift_us: where the RGB frames sit on the event clock (the views' current
  // shift); unset: the sequence's (FramesShiftUs).
  void run_range(std::shared_ptr<Sequence> seq, ttc::TargetChoice target, ttc::TtcRunOptions options,
                 std::vector<ttc::TtcMethod> methods, qint64 from_us, qint64 to_us,
                 std::optional<qint64> frames_shift_us = std::nullopt);
  // One estimate of the window ending at t_us; ignored while a job runs.
  // `images`: also the IWE before and after warping (null images without).
  void run_at(std::shared_ptr<Sequence> seq, ttc::TargetChoice target, ttc::TtcRunOptions options, qint64 t_us,
              std::optional<qint64> frames_shift_us = std::nullopt, bool images = true);
  void cancel();
  bool running() const { return running_; }

  // Results of the last range run, by method (GUI thread, after finished()).
  const std::vector<ttc::AblationRow>& table() const { return table_; }
  const std::vector<ttc::TtcEstimate>& estimates(const QString& method) const;

 signals:
  void progress(double fraction, const QString& method);
  // One gated estimate of `method` (ttc_s is +inf when there is none yet).
  void estimated(const QString& method, qint64 t_us, double ttc_s, double iwe_contrast, bool valid);
  void finished(bool ok, const QString& message);
  // The playhead estimate: text summary, the IWE without and with the warp, the focus
  // of expansion in both cameras (NaN when there is none) and the box region.
  // `a`: the estimate's time-variant affine parameters (a_x, a_y, a_z), empty without one.
  // The playhead estimate's numbers (after playhead_result): TTC (s; NaN or inf
  // without one), IWE contrast, and whether it is valid.
  void playhead_estimate(qint64 t_us, double ttc_s, double contrast, bool valid);
  void playhead_result(qint64 t_us, const QString& summary, const QImage& before, const QImage& after,
                       const QPointF& foe_event, const QPointF& foe_rgb, const QRectF& region, const QString& label,
                       const QVector<double>& a);

 private:
  void join();
  // The inputs for a run, rebuilt only when the sequence or the target changes (an
  // undistortion table costs a Newton solve per pixel; scrubbing would redo it per
  // estimate). Worker thread only: runs never overlap.
  Result<ttc::TtcInputs> Inputs(const std::shared_ptr<Sequence>& seq, const ttc::TargetChoice& target, bool with_frames,
                                std::optional<qint64> frames_shift_us);

  struct CachedInputs {
    std::weak_ptr<Sequence> seq;
    ttc::TargetChoice target;
    ttc::TtcInputs inputs;
    std::unique_ptr<io::FrameSource> frames;  // when opened for rgb-foe
  };
  std::optional<CachedInputs> cache_;
  GuiHandover handover_;  // before the worker: it outlives the join
  std::thread worker_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> running_{false};
  std::vector<ttc::AblationRow> table_;
  std::vector<std::pair<QString, std::vector<ttc::TtcEstimate>>> results_;
};

// The IWE as an 8-bit image (brightness scaled to its 99.5th percentile).
QImage IweImage(const cv::Mat& iwe);
// The run's estimate of `method` shown at t_us, as the plot holds it: the latest one at
// or before t_us, if it is at most max_age_us old; "" when there is none. An invalid
// one reads "METHOD at T s: no estimate: REASON".
QString RunEstimateAt(const QString& method, const std::vector<ttc::TtcEstimate>& estimates, qint64 t_us,
                      qint64 max_age_us);
// The TTC panel's text for one estimate at the playhead: TTC, motion, events and
// runtime; for an estimate that could not be made, why, and no numbers.
QString PlayheadEstimateText(const ttc::TtcEstimate& e);

}  // namespace saccade::app
